// The cart stack as real processes over loopback LCM in lock-step: ms-vision,
// ms-range-fusion --mode sonar, ms-visual-servo and ms-o2a. The test plays the simulator
// (kinematic cart, ms::render camera, ray-cast sonar, publishing TASK, SONAR, IMAGE, DEPTH,
// STATE last) and, until ms-arbiter lands, the blend of eqs. 14-15 from the logged
// FEATURES and CLOSEST_OBSTACLE. Judged from ground truth.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "cart_world.h"
#include "harness.h"
#include "motionstack/closest_obstacle_t.hpp"
#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/image_features_t.hpp"
#include "motionstack/image_t.hpp"
#include "motionstack/node_status_t.hpp"
#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;
using namespace cart_test;
using motionstack::controller_cmd_t;

namespace {

const std::string kRobot = "cart1";

motionstack::image_t toImage(const cv::Mat& m, int8_t fmt, int64_t utime,
                             const ms::render::Intrinsics& K) {
  motionstack::image_t im{};
  im.utime = utime;
  im.robot = kRobot;
  im.width = m.cols;
  im.height = m.rows;
  im.stride = static_cast<int32_t>(m.step[0]);
  im.pixel_format = fmt;
  im.fx = K.fx;
  im.fy = K.fy;
  im.cx = K.cx;
  im.cy = K.cy;
  im.size = static_cast<int32_t>(m.step[0] * m.rows);
  im.data.assign(m.data, m.data + im.size);
  return im;
}

struct Inbox {
  std::map<int64_t, controller_cmd_t> vs, o2a;
  std::map<int64_t, motionstack::image_features_t> feat;
  std::map<int64_t, motionstack::closest_obstacle_t> obs;
  std::set<std::string> nodes;
  long rejected_vision = 0;
  std::string last_reject;
};

template <class T>
bool decode(const lcm::ReceiveBuffer* rb, T* m) {
  try {
    return m->decode(rb->data, 0, rb->data_size) >= 0;
  } catch (...) {
    return false;
  }
}

class CartStack {
 public:
  explicit CartStack(bool all = true) : url_(ms::isolatedUrl()), g_(url_), l_(url_) {
    g_.spawn(bin("ms-vision"), {"--robot", kRobot});
    if (all) {
      g_.spawn(bin("ms-range-fusion"), {"--mode", "sonar", "--robot", kRobot});
      g_.spawn(bin("ms-visual-servo"), {"--robot", kRobot});
      g_.spawn(bin("ms-o2a"), {"--robot", kRobot});
    }
    n_nodes_ = all ? 4 : 1;
    auto& lc = l_.lcm();
    ms::test::bigQueue(
        lc.subscribeFunction(kRobot + ".CMD_VISUAL_SERVO", &CartStack::onCmd, &in_.vs));
    ms::test::bigQueue(lc.subscribeFunction(kRobot + ".CMD_O2A", &CartStack::onCmd, &in_.o2a));
    ms::test::bigQueue(lc.subscribeFunction(kRobot + ".FEATURES", &CartStack::onFeat, &in_));
    ms::test::bigQueue(lc.subscribeFunction(kRobot + ".CLOSEST_OBSTACLE", &CartStack::onObs, &in_));
    ms::test::bigQueue(lc.subscribeFunction(kRobot + ".NODE_STATUS", &CartStack::onStatus, &in_));
  }
  bool waitUp(double timeout_s) {
    return spinUntil(timeout_s, [&] { return static_cast<int>(in_.nodes.size()) >= n_nodes_; });
  }
  bool spinUntil(double timeout_s, const std::function<bool()>& done) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      l_.lcm().handleTimeout(10);
    }
    return true;
  }
  template <class T>
  void publish(const std::string& topic, const T& m) {
    l_.lcm().publish(kRobot + "." + topic, &m);
  }
  void publishRaw(const std::string& topic, const std::vector<uint8_t>& b) {
    l_.lcm().publish(kRobot + "." + topic, b.data(), static_cast<unsigned>(b.size()));
  }
  Inbox& in() { return in_; }
  ProcessGroup& group() { return g_; }

 private:
  static void onCmd(const lcm::ReceiveBuffer* rb, const std::string&,
                    std::map<int64_t, controller_cmd_t>* m) {
    controller_cmd_t c;
    if (decode(rb, &c)) (*m)[c.ref_utime] = c;
  }
  static void onFeat(const lcm::ReceiveBuffer* rb, const std::string&, Inbox* in) {
    motionstack::image_features_t f;
    if (decode(rb, &f)) in->feat[f.utime] = f;
  }
  static void onObs(const lcm::ReceiveBuffer* rb, const std::string&, Inbox* in) {
    motionstack::closest_obstacle_t o;
    if (decode(rb, &o)) in->obs[o.utime] = o;
  }
  static void onStatus(const lcm::ReceiveBuffer* rb, const std::string&, Inbox* in) {
    motionstack::node_status_t s;
    if (!decode(rb, &s)) return;
    in->nodes.insert(s.node);
    if (s.node == "ms-vision") {
      in->rejected_vision = s.rejected;
      in->last_reject = s.last_reject;
    }
  }
  std::string url_;
  ProcessGroup g_;
  Listener l_;
  Inbox in_;
  int n_nodes_ = 4;
};

motionstack::range_scan_t toScan(const ms::range_fusion::SonarScan& s, int64_t utime) {
  motionstack::range_scan_t m{};
  m.utime = utime;
  m.robot = kRobot;
  m.n = static_cast<int32_t>(s.angles.size());
  m.angles = s.angles;
  m.ranges = s.ranges;
  m.cone_half_angle = s.cone_half_angle;
  m.min_range = 0;
  m.max_range = s.max_range;
  m.origin_radius = s.origin_radius;
  return m;
}

struct Outcome {
  int ticks = 0, answered = 0, visible = 0;
  double min_clearance = 1e9, min_d_occ = 1e9, max_dmu = 0, final_rms = 1e9;
  double max_mu_coll = 0, max_mu_occ = 0;
  int8_t last_vs_status = -1;
};

Outcome runMission(const World& w, int ticks) {
  CartStack st;
  EXPECT_TRUE(st.waitUp(15)) << "stack did not come up";
  Outcome o;
  Pose p;
  ms::render::Frame frame;
  double mu_prev = -1;
  const int64_t t0 = 1000000;
  for (int k = 0; k < ticks; ++k) {
    const int64_t ut = t0 + k * 150000;
    if (k == 0) {
      motionstack::task_t t{};
      t.utime = ut;
      t.robot = kRobot;
      t.task = "visual_servo";
      t.n_params = 0;
      st.publish("TASK", t);
    }
    ms::render::render(w.scene, w.camera(p), w.K, &frame);
    st.publish("SONAR", toScan(w.sonar(p), ut));
    st.publish("IMAGE", toImage(frame.rgb, motionstack::image_t::RGB8, ut, w.K));
    st.publish("DEPTH", toImage(frame.depth_mm, motionstack::image_t::DEPTH16_MM, ut, w.K));
    motionstack::robot_state_t s{};
    s.utime = ut;
    s.robot = kRobot;
    s.x = p.x;
    s.y = p.y;
    s.theta = p.th;
    s.pan = p.pan;
    st.publish("STATE", s);
    ++o.ticks;
    auto& in = st.in();
    const bool ok = st.spinUntil(5.0, [&] {
      return in.vs.count(ut) && in.o2a.count(ut) && in.feat.count(ut) && in.obs.count(ut);
    });
    if (!ok) continue;  // counted as unanswered; the cart holds still (zero command)
    ++o.answered;
    const auto& f = in.feat[ut];
    const auto& ob = in.obs[ut];
    const auto& vs = in.vs[ut];
    const auto& oa = in.o2a[ut];
    o.visible += f.target_visible ? 1 : 0;
    if (f.occluder_present) o.min_d_occ = std::min(o.min_d_occ, f.D_occ);
    const double mu_occ = f.occluder_present ? ramp(f.D_occ, 30, 80) : 0.0;
    const double mu_coll = ob.valid ? ramp(ob.d_ob, 0.4, 0.7) : 0.0;
    const double mu = (1 - mu_occ) * mu_coll + mu_occ;
    if (mu_prev >= 0) o.max_dmu = std::max(o.max_dmu, std::abs(mu - mu_prev));
    mu_prev = mu;
    o.max_mu_coll = std::max(o.max_mu_coll, mu_coll);
    o.max_mu_occ = std::max(o.max_mu_occ, mu_occ);
    const Eigen::Vector3d qvs(vs.vx, vs.omega, vs.pan_rate), qoa(oa.vx, oa.omega, oa.pan_rate);
    o.final_rms = 1e9;
    for (std::size_t i = 0; i < vs.diag_names.size(); ++i)
      if (vs.diag_names[i] == "rms_px") o.final_rms = vs.diag_values[i];
    o.last_vs_status = vs.status;
    o.min_clearance = std::min(o.min_clearance, w.clearance(p));
    p = integrate(p, (1 - mu) * qvs + mu * qoa, 0.15);
    // Drop old entries.
    in.vs.erase(ut);
    in.o2a.erase(ut);
  }
  return o;
}

}  // namespace

TEST(CartProcesses, Task1LockStepThroughRealProcesses) {
  const Outcome o = runMission(task1World(), 300);
  std::printf(
      "processes task1: answered %d/%d, clearance %.3f m, min D_occ %.1f px, visible "
      "%d, final rms %.3f px, max dmu %.3f\n",
      o.answered, o.ticks, o.min_clearance, o.min_d_occ, o.visible, o.final_rms, o.max_dmu);
  EXPECT_EQ(o.answered, o.ticks);
  EXPECT_GT(o.min_clearance, 0.0);
  EXPECT_EQ(o.visible, o.ticks);
  EXPECT_GT(o.min_d_occ, 0.0);
  EXPECT_LT(o.final_rms, 1.0);
  EXPECT_EQ(o.last_vs_status, controller_cmd_t::DONE);
  EXPECT_LT(o.max_dmu, 0.3);
  EXPECT_GT(o.max_mu_coll, 0.3);
}

TEST(CartProcesses, Task2LockStepThroughRealProcesses) {
  const Outcome o = runMission(task2World(), 300);
  std::printf(
      "processes task2: answered %d/%d, clearance %.3f m, min D_occ %.1f px, visible "
      "%d, final rms %.3f px, max dmu %.3f\n",
      o.answered, o.ticks, o.min_clearance, o.min_d_occ, o.visible, o.final_rms, o.max_dmu);
  EXPECT_EQ(o.answered, o.ticks);
  EXPECT_GT(o.min_clearance, 0.0);
  EXPECT_EQ(o.visible, o.ticks);
  EXPECT_LT(o.final_rms, 1.0);
  EXPECT_LT(o.max_dmu, 0.3);
}

// Bad images: empty/truncated messages are rejected by the guarded decode (counted);
// a wrong-size image pair is rejected with a reason and still answered with FEATURES
// (target_visible = false) so that exact-mode consumers do not stall.
TEST(CartProcesses, VisionRejectsBadImagesAndKeepsAnswering) {
  CartStack st(false);
  ASSERT_TRUE(st.waitUp(15)) << "ms-vision did not come up";
  World w = task1World();
  ms::render::Frame frame;
  ms::render::render(w.scene, w.camera(Pose{}), w.K, &frame);
  auto im = toImage(frame.rgb, motionstack::image_t::RGB8, 1000, w.K);
  auto dp = toImage(frame.depth_mm, motionstack::image_t::DEPTH16_MM, 1000, w.K);
  // 1. Truncated colour image.
  std::vector<uint8_t> buf(im.getEncodedSize());
  im.encode(buf.data(), 0, static_cast<int>(buf.size()));
  buf.resize(buf.size() / 2);
  st.publishRaw("IMAGE", buf);
  // 2. Empty image (0 x 0).
  motionstack::image_t empty = im;
  empty.width = empty.height = empty.stride = empty.size = 0;
  empty.data.clear();
  st.publish("IMAGE", empty);
  // 3. Size inconsistent with its data.
  motionstack::image_t bad = im;
  bad.height = 100;
  st.publish("IMAGE", bad);
  auto& in = st.in();
  ASSERT_TRUE(st.spinUntil(5, [&] { return in.rejected_vision >= 3; }))
      << "rejected " << in.rejected_vision;
  // 4. A consistent but wrong-size pair (colour and depth sizes differ): answered.
  cv::Mat small;
  cv::resize(frame.rgb, small, cv::Size(320, 240), 0, 0, cv::INTER_NEAREST);
  auto im2 = toImage(small, motionstack::image_t::RGB8, 2000, w.K);
  auto dp2 = toImage(frame.depth_mm, motionstack::image_t::DEPTH16_MM, 2000, w.K);
  st.publish("IMAGE", im2);
  st.publish("DEPTH", dp2);
  ASSERT_TRUE(st.spinUntil(5, [&] { return in.feat.count(2000) > 0; }));
  EXPECT_FALSE(in.feat[2000].target_visible);
  ASSERT_TRUE(st.spinUntil(5, [&] { return in.rejected_vision >= 4; }));
  EXPECT_NE(in.last_reject.find("sizes differ"), std::string::npos) << in.last_reject;
  // 5. A good pair is still processed.
  im.utime = dp.utime = 3000;
  st.publish("IMAGE", im);
  st.publish("DEPTH", dp);
  ASSERT_TRUE(st.spinUntil(5, [&] { return in.feat.count(3000) > 0; }));
  EXPECT_TRUE(in.feat[3000].target_visible);
}
