// ms-compare-truth (tools/compare_truth): two lock-step runs of one scenario have
// bit-identical ground truth; a perturbed run differs, and the tool says where.
#include <gtest/gtest.h>

#include <cstring>
#include <lcm/lcm-cpp.hpp>

#include "harness.h"
#include "motionstack/sim_status_t.hpp"
#include "ms/lcm_url.h"
#include "truth_log.h"

using namespace ms::test;

namespace {

/// Runs ms-sim on a scenario with the trivial responder and writes every message it
/// published into an LCM log file (in arrival order); returns the log's path.
std::string record(const std::string& scenario, const std::vector<std::string>& responder,
                   const std::string& tag) {
  ProcessGroup g(ms::isolatedUrl());
  g.spawn(bin("ms-sim-responder"), responder);
  ms::Bus lcm(g.url());  // every port: SIM_STATUS on the world port, R.* on the robots'
  lcm.setDefaultQueueCapacity(100000);
  const std::string path = tempDir("compare_truth") + "/" + tag + ".lcm";
  struct Ctx {
    lcm::LogFile* log;
    int64_t n = 0;
  };
  lcm::LogFile log(path, "w");
  Ctx ctx{&log};
  bigQueue(lcm.subscribeFunction(
      ".*",
      +[](const lcm::ReceiveBuffer* rb, const std::string& ch, Ctx* c) {
        lcm::LogEvent e;
        e.eventnum = c->n++;
        e.timestamp = c->n;
        e.channel = ch;
        e.datalen = static_cast<int32_t>(rb->data_size);
        e.data = rb->data;
        c->log->writeEvent(&e);
      },
      &ctx));
  const pid_t sim = g.spawn(bin("ms-sim"), {src("sim/scenarios/" + scenario)});
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < end && g.alive(sim)) lcm.handleTimeout(20);
  while (lcm.handleTimeout(200) > 0) {
  }
  const auto code = g.wait(sim, 1.0);
  EXPECT_EQ(code.value_or(-1), 0) << g.logOf(sim);
  return path;
}

int compareTool(const std::string& a, const std::string& b, std::string* out) {
  ProcessGroup g(ms::isolatedUrl());
  const std::string log = tempDir("compare_truth") + "/tool.txt";
  const pid_t p = g.spawn(bin("ms-compare-truth"), {a, b}, log);
  const auto code = g.wait(p, 30);
  *out = readFile(log);
  return code.value_or(-1);
}

}  // namespace

TEST(CompareTruth, TwoRunsIdenticalPerturbedRunDiffers) {
  const std::vector<std::string> r = {"--robots", "omni1", "--vx",    "1.5",
                                      "--vy",     "0.4",   "--omega", "0.8"};
  auto perturbed = r;
  perturbed[3] = "1.51";  // a command 1 cm/s faster
  const std::string a = record("sim_smoke_omni.yaml", r, "a");
  const std::string b = record("sim_smoke_omni.yaml", r, "b");
  const std::string c = record("sim_smoke_omni.yaml", perturbed, "c");

  const auto ta = ms::truth::readTruth(a), tb = ms::truth::readTruth(b),
             tc = ms::truth::readTruth(c);
  ASSERT_EQ(ta.size(), 151u);  // 3 s at 50 Hz, t = 0 included
  const auto same = ms::truth::compare(ta, tb);
  EXPECT_TRUE(same.same) << same.first;
  EXPECT_EQ(same.compared, 151);
  const auto diff = ms::truth::compare(ta, tc);
  EXPECT_FALSE(diff.same);
  EXPECT_NE(diff.first.find("body 'omni1'"), std::string::npos) << diff.first;

  std::string out;
  EXPECT_EQ(compareTool(a, b, &out), 0) << out;
  EXPECT_NE(out.find("identical: 151 SIM_STATUS messages"), std::string::npos) << out;
  EXPECT_EQ(compareTool(a, c, &out), 1) << out;
  EXPECT_NE(out.find("different: tick "), std::string::npos) << out;
  EXPECT_EQ(compareTool(a, "/nonexistent.lcm", &out), 2) << out;
}

// The hand-written reader: fields appended after rejected_actuation are ignored (a log
// from before such a field compares with one from after), a truncated payload is refused,
// and every double is compared by its bits (0.0 vs -0.0 differ).
TEST(CompareTruth, ReaderIgnoresAppendedFieldsRefusesTruncatedComparesBits) {
  motionstack::sim_status_t m{};
  m.utime = 20000;
  m.tick = 1;
  m.scenario = "s";
  motionstack::body_state_t b{};
  b.name = "r";
  b.kind = "robot";
  b.x = 1.25;
  m.bodies.push_back(b);
  m.n_bodies = 1;
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  ms::truth::Status s;
  ASSERT_TRUE(ms::truth::parseStatus(buf.data(), buf.size(), &s));
  EXPECT_EQ(s.utime, 20000);
  ASSERT_EQ(s.bodies.size(), 1u);
  EXPECT_EQ(s.bodies[0].name, "r");
  EXPECT_EQ(s.bodies[0].v[0], 1.25);
  auto longer = buf;
  longer.insert(longer.end(), {0, 0, 0, 2, 1, 0});  // a field added at the end
  ms::truth::Status s2;
  ASSERT_TRUE(ms::truth::parseStatus(longer.data(), longer.size(), &s2));
  EXPECT_TRUE(ms::truth::compare({s}, {s2}).same);
  // Every cut inside the compared prefix is refused; the prefix ends before n_front (an
  // int32 with no entries here), the field appended for the front face.
  const std::size_t prefix = buf.size() - 4;
  ASSERT_EQ(m.n_front, 0);
  for (std::size_t cut = 0; cut < buf.size(); ++cut) {
    ms::truth::Status t;
    EXPECT_EQ(ms::truth::parseStatus(buf.data(), cut, &t), cut >= prefix) << cut;
  }
  ms::truth::Status z = s, nz = s;
  z.bodies[0].v[1] = 0.0;
  nz.bodies[0].v[1] = -0.0;
  const auto d = ms::truth::compare({z}, {nz});
  EXPECT_FALSE(d.same);
  EXPECT_NE(d.first.find("body 'r' y"), std::string::npos) << d.first;
  EXPECT_FALSE(ms::truth::compare({s}, {s, s}).same);  // a missing message
}
