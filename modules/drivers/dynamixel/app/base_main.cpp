// ms-dxl-base: drives a wheel base of DYNAMIXEL X-series servos (omni3, diffdrive,
// cart_pan) over Protocol 2.0 and speaks the simulator's LCM interface: publishes
// <robot>.STATE from wheel odometry every period (stamped with the robot clock) and
// applies the newest <robot>.ACTUATION through inverse kinematics, saturated to the
// base's limits. Start-up: ping every id (a missing one is named, exit 1), check the model
// number, velocity mode with torque off, torque on. Each period one Sync Read of Present
// Velocity + Present Position (128..135) for all ids; one Sync Write of Goal Velocity (104)
// when an ACTUATION arrives. Safety: no ACTUATION for watchdog_periods -> zero; estop
// latches zero until a `reset` task; SIGINT/SIGTERM -> zero, torque off, exit 0; a missing
// reply is retried once and counted; bus_lost_after consecutive failed periods (or the
// port closing) -> zero as far as possible, "bus lost" on NODE_STATUS, exit 1; a status
// with the alert bit -> Hardware Error Status read and reported by name, robot stopped
// until a `reset` task reboots the servo. Authentication (docs/SECURITY.md): with a key
// (--auth-key FILE or $MS_AUTH_KEY_FILE) an ACTUATION or a `reset` TASK is applied only when
// its HMAC verifies and its sequence number is newer; forged and replayed ones are dropped
// and counted on NODE_STATUS (channel "auth"), so no other process on the host can drive the
// wheels or clear an e-stop.
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <set>
#include <sstream>

#include "motionstack/actuation_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "ms/auth.h"
#include "ms/cli.h"
#include "ms/dynamixel/base_config.h"
#include "ms/dynamixel/base_control.h"
#include "ms/dynamixel/bus.h"
#include "ms/dynamixel/control_table.h"
#include "ms/module.h"
#include "ms/node.h"

using namespace ms::dxl;
using Clock = std::chrono::steady_clock;

namespace {

const char* kProg = "ms-dxl-base";

int64_t robotClockUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

std::vector<uint8_t> u32(int32_t v) {
  std::vector<uint8_t> d;
  putU32(&d, static_cast<uint32_t>(v));
  return d;
}

// Request with one retry on a timeout or a corrupted reply.
Bus::Reply retry(const std::function<Bus::Reply()>& f, long* retries) {
  Bus::Reply r = f();
  if (r.result == Bus::Result::Timeout) {
    ++*retries;
    r = f();
  }
  return r;
}

struct Driver {
  BaseConfig cfg;
  SerialPort port;
  std::unique_ptr<Bus> bus;
  std::vector<uint32_t> limits;  // Velocity Limit per servo
  long retries = 0, failed_periods = 0, overruns = 0;

  std::string where() const { return cfg.port + " at " + std::to_string(cfg.baud) + " baud"; }

  // Writes one register of servo i; "" or the error.
  std::string writeReg(std::size_t i, uint16_t address, const std::vector<uint8_t>& data) {
    const uint8_t id = cfg.ids[i];
    const Bus::Reply r = retry([&] { return bus->write(id, address, data); }, &retries);
    if (r.result == Bus::Result::Ok) return "";
    if (r.result == Bus::Result::Timeout) return "no reply";
    if (r.result == Bus::Result::PortLost) return "port lost";
    std::string e = statusErrorName(r.packet.error());
    if (r.packet.error() & kAlertBit) e += " (hardware alert: " + hardwareErrorOf(i) + ")";
    return e;
  }

  std::string hardwareErrorOf(std::size_t i) {
    const Bus::Reply r =
        retry([&] { return bus->read(cfg.ids[i], addr::kHardwareErrorStatus, 1); }, &retries);
    if (r.result != Bus::Result::Ok || r.packet.data().size() != 1)
      return "Hardware Error Status unreadable";
    return hardwareErrorNames(r.packet.data()[0]);
  }

  // Velocity mode with torque off, then torque on. Returns "" or the error.
  std::string initServo(std::size_t i) {
    std::string e;
    if (!(e = writeReg(i, addr::kTorqueEnable, {0})).empty()) return "torque off: " + e;
    if (!(e = writeReg(i, addr::kOperatingMode, {kVelocityMode})).empty())
      return "velocity mode: " + e;
    if (!(e = writeReg(i, addr::kProfileAcceleration, u32(cfg.profile_acceleration))).empty())
      return "profile acceleration: " + e;
    if (!(e = writeReg(i, addr::kGoalVelocity, u32(0))).empty()) return "goal velocity: " + e;
    const Bus::Reply r =
        retry([&] { return bus->read(cfg.ids[i], addr::kVelocityLimit, 4); }, &retries);
    if (r.result != Bus::Result::Ok || r.packet.data().size() != 4)
      return "velocity limit unreadable";
    limits[i] = getU32(r.packet.data().data());
    if (!(e = writeReg(i, addr::kTorqueEnable, {1})).empty()) return "torque on: " + e;
    return "";
  }

  void writeGoals(const std::vector<int32_t>& units) {
    std::vector<std::vector<uint8_t>> data;
    for (int32_t u : units) data.push_back(u32(u));
    bus->syncWrite(addr::kGoalVelocity, 4, cfg.ids, data);
  }

  void stopAndTorqueOff() {
    writeGoals(std::vector<int32_t>(cfg.ids.size(), 0));
    for (std::size_t i = 0; i < cfg.ids.size(); ++i) {
      const std::string e = writeReg(i, addr::kTorqueEnable, {0});
      if (!e.empty()) ms::logWarn("%s: torque off failed: %s", cfg.servoName(i).c_str(), e.c_str());
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli(kProg,
              "DYNAMIXEL X-series wheel base driver (Protocol 2.0): <robot>.STATE from odometry, "
              "applies <robot>.ACTUATION (see the source header).");
  std::string port, model, ids;
  int baud = 0, margin = 0;
  std::string odo_file;
  double odo_resume_s = 30;
  bool ping_only = false;
  std::string auth_key;
  cli.option("--auth-key", "FILE",
             "HMAC key file (mode 0600; default $MS_AUTH_KEY_FILE): apply only authenticated "
             "ACTUATION and reset TASKs (docs/SECURITY.md)",
             &auth_key);
  cli.option("--port", "DEVICE", "serial device (default: the params file's, /dev/ttyUSB0)", &port);
  cli.option("--baud", "N", "bus rate (default: the params file's, 57600)", &baud);
  cli.option("--model", "omni3|diffdrive|cart_pan", "base model (default: the params file's)",
             &model);
  cli.option("--ids", "1,2,3", "servo ids: wheels in the robot file's order, then the pan servo",
             &ids);
  cli.option("--reply-margin-ms", "MS",
             "reply timeout beyond the bytes' transmission time (params: reply_margin_ms, 10)",
             &margin);
  cli.option("--odometry-file", "FILE",
             "keep the pose in FILE (rewritten every second and at exit) and resume from it "
             "when it is younger than --odometry-resume-s: a restarted driver keeps its pose",
             &odo_file);
  cli.option("--odometry-resume-s", "S", "(30)", &odo_resume_s);
  cli.flag("--ping-only", "ping every id, print its model number, exit (0: all answered)",
           &ping_only);
  cli.parse(argc, argv);
  ms::setLogName(kProg);

  Driver d;
  if (!ms::loadModuleParams(kProg, [&] {
        if (!cli.params.empty())
          d.cfg = BaseConfig::fromParams(ms::Params::load(cli.params), model);
        else
          d.cfg = BaseConfig::defaults(parseModel(model.empty() ? "omni3" : model));
        if (!port.empty()) d.cfg.port = port;
        if (baud) d.cfg.baud = baud;
        if (margin > 0) d.cfg.reply_margin_ms = margin;
        if (!ids.empty()) d.cfg.ids = parseIds(ids);
        d.cfg.check();
      }))
    return 2;
  BaseConfig& cfg = d.cfg;
  ms::auth::Key key;
  {
    std::string err;
    if (!ms::auth::keyFor(auth_key, &key, &err)) {
      std::fprintf(stderr, "%s: %s\n", kProg, err.c_str());
      return 2;
    }
  }
  if (!isDynamixelBaud(cfg.baud)) {
    std::fprintf(stderr, "%s: baud %d is not a DYNAMIXEL rate (%s)\n", kProg, cfg.baud,
                 dynamixelBauds().c_str());
    return 1;
  }
  std::string err;
  if (!d.port.open(cfg.port, cfg.baud, &err)) {
    std::fprintf(stderr, "%s: %s\n", kProg, err.c_str());
    return 1;
  }
  d.bus = std::make_unique<Bus>(&d.port, cfg.reply_margin_ms);
  d.limits.assign(cfg.ids.size(), 0);
  ms::installStopHandlers();

  // --- ping every id -------------------------------------------------------------
  std::vector<std::string> missing;
  std::vector<uint16_t> models(cfg.ids.size(), 0);
  for (std::size_t i = 0; i < cfg.ids.size(); ++i) {
    const Bus::Reply r = retry([&] { return d.bus->ping(cfg.ids[i]); }, &d.retries);
    if (r.result == Bus::Result::PortLost) {
      std::fprintf(stderr, "%s: %s closed while pinging\n", kProg, cfg.port.c_str());
      return 1;
    }
    if (r.result == Bus::Result::Timeout || r.packet.data().size() < 3) {
      missing.push_back(cfg.servoName(i));
      continue;
    }
    models[i] = getU16(r.packet.data().data());
    if (ping_only) {
      const std::string name = modelName(models[i]);
      std::printf("%s: model %u%s%s%s, firmware %u%s\n", cfg.servoName(i).c_str(), models[i],
                  name.empty() ? "" : " (", name.c_str(), name.empty() ? "" : ")",
                  r.packet.data()[2], (r.packet.error() & kAlertBit) ? ", HARDWARE ALERT" : "");
    }
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (missing.size() == cfg.ids.size()) {
    std::fprintf(stderr,
                 "%s: no servo answered on %s (%s): check power, wiring and --baud (X-series "
                 "factory default 57600)\n",
                 kProg, d.where().c_str(), join(missing).c_str());
    return 1;
  }
  if (!missing.empty()) {
    std::fprintf(stderr, "%s: no reply from %s on %s\n", kProg, join(missing).c_str(),
                 d.where().c_str());
    return 1;
  }
  if (ping_only) return 0;
  for (std::size_t i = 0; i < cfg.ids.size(); ++i) {
    if (cfg.servo_models.empty()) break;
    bool ok = false;
    for (int m : cfg.servo_models) ok = ok || m == models[i];
    if (!ok) {
      std::fprintf(stderr, "%s: %s is model %u (%s), not one of servo_models in the params\n",
                   kProg, cfg.servoName(i).c_str(), models[i], modelName(models[i]).c_str());
      return 1;
    }
  }
  // --- velocity mode, torque on ------------------------------------------------------
  for (std::size_t i = 0; i < cfg.ids.size(); ++i) {
    const std::string e = d.initServo(i);
    if (!e.empty()) {
      std::fprintf(stderr, "%s: %s: %s\n", kProg, cfg.servoName(i).c_str(), e.c_str());
      d.stopAndTorqueOff();
      return 1;
    }
  }
  // The servos' Velocity Limit bounds the wheel speeds.
  auto& g = cfg.geometry;
  for (int i = 0; i < g.wheels(); ++i)
    g.wheel_speed_max = std::min(g.wheel_speed_max, d.limits[i] * kVelocityUnitRadS);
  if (g.hasPan())
    g.pan_rate_max = std::min(g.pan_rate_max, d.limits[2] * kVelocityUnitRadS / g.pan_ratio);
  ms::logInfo("%zu servos ready on %s (%s), wheel speed limit %.2f rad/s", cfg.ids.size(),
              d.where().c_str(), modelString(cfg.model).c_str(), g.wheel_speed_max);

  // --- LCM ----------------------------------------------------------------------------
  ms::Node node(cli.lcm_url, kProg);
  const std::string& R = cli.robot;
  if (!ms::startModuleNode(node, R)) {
    d.stopAndTorqueOff();
    return 1;
  }
  CommandGate gate(cfg);
  Odometry odo(cfg);
  auto saveOdometry = [&] {
    if (odo_file.empty()) return;
    const std::string tmp = odo_file + ".tmp";
    if (FILE* f = std::fopen(tmp.c_str(), "w")) {
      std::fprintf(f, "%.9f %.9f %.9f %.9f\n", odo.pose().x, odo.pose().y, odo.pose().theta,
                   odo.pan());
      std::fclose(f);
      std::rename(tmp.c_str(), odo_file.c_str());
    }
  };
  if (!odo_file.empty()) {
    struct stat st {};
    if (stat(odo_file.c_str(), &st) == 0 &&
        std::difftime(std::time(nullptr), st.st_mtime) <= odo_resume_s) {
      Pose2 p;
      double pan = 0;
      FILE* f = std::fopen(odo_file.c_str(), "r");
      if (f && std::fscanf(f, "%lf %lf %lf %lf", &p.x, &p.y, &p.theta, &pan) == 4 &&
          std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta)) {
        odo.setPose(p);
        ms::logInfo("resuming odometry from %s: %.3f %.3f %.3f", odo_file.c_str(), p.x, p.y,
                    p.theta);
      }
      if (f) std::fclose(f);
    }
  }
  long period = 0;
  bool wrote = false;
  std::set<std::size_t> faulted;
  std::vector<double> act_to_write_us;  // ACTUATION received -> Sync Write written

  auto apply = [&](bool force) {
    const BodyCommand c = gate.output(period, odo.pan());
    const auto units = goalUnits(cfg, c, d.limits);
    bool zero = true;
    for (int32_t u : units) zero = zero && u == 0;
    if (force || zero) d.writeGoals(units);
  };
  ms::auth::Verifier act_auth, task_auth;
  // True when the message may be applied: no key, or it verifies (a benign exact repeat is
  // ignored without being counted).
  auto authentic = [&](const auto& m, ms::auth::Verifier* v, const char* what) {
    if (!key.valid()) return true;
    std::string why;
    const auto verdict = ms::auth::verify(m, key, v, &why);
    if (verdict == ms::auth::Verdict::Reject) node.reject("auth", std::string(what) + ": " + why);
    return verdict == ms::auth::Verdict::Accept;
  };
  if (key.valid()) ms::logInfo("authenticated commands only (key %s)", key.path.c_str());
  node.subscribe<motionstack::actuation_t>(
      ms::channel(R, "ACTUATION"), [&](const motionstack::actuation_t& a, const std::string&) {
        if (!a.robot.empty() && a.robot != R) return;
        if (!authentic(a, &act_auth, "ACTUATION")) return;
        BodyCommand c;
        c.twist = {a.vx, a.vy, a.omega};
        c.pan_rate = a.pan_rate;
        const auto t0 = Clock::now();
        gate.onActuation(c, a.estop, period);
        apply(true);
        wrote = true;
        if (act_to_write_us.size() < 100000)
          act_to_write_us.push_back(
              std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      });
  node.subscribe<motionstack::task_t>(
      ms::channel(R, "TASK"), [&](const motionstack::task_t& t, const std::string&) {
        if ((!t.robot.empty() && t.robot != R) || t.task != "reset") return;
        if (!authentic(t, &task_auth, "reset TASK")) return;
        gate.reset();
        if (faulted.empty()) return;
        std::string e;
        for (std::size_t i : faulted) {
          const Bus::Reply r = retry([&] { return d.bus->reboot(cfg.ids[i]); }, &d.retries);
          if (r.result != Bus::Result::Ok) e = cfg.servoName(i) + ": reboot failed";
          if (e.empty()) e = d.initServo(i);
          if (!e.empty()) break;
        }
        if (e.empty()) {
          ms::logInfo("reset: servos rebooted, torque on");
          faulted.clear();
          gate.clearFault();
        } else {
          ms::logError("reset failed: %s", e.c_str());
        }
      });

  const std::string state_ch = ms::channel(R, "STATE");
  const auto period_d =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(cfg.period_s));
  auto next = Clock::now();
  auto next_status = next;
  int consecutive_fail = 0;
  long last_logged = -1;
  std::string exit_reason;

  while (!ms::stopRequested()) {
    if (!wrote) apply(false);  // holds the command; writes zeros when stopped
    wrote = false;
    // One Sync Read of Present Velocity + Present Position for all ids (retry the missing).
    bool lost = false;
    auto got = d.bus->syncRead(addr::kPresentVelocity, 8, cfg.ids, &lost);
    if (!lost && got.size() < cfg.ids.size()) {
      ++d.retries;
      std::vector<uint8_t> rest;
      for (uint8_t id : cfg.ids)
        if (!got.count(id)) rest.push_back(id);
      for (auto& kv : d.bus->syncRead(addr::kPresentVelocity, 8, rest, &lost)) got.insert(kv);
    }
    if (lost) {
      exit_reason = "bus lost: " + cfg.port + " closed (adapter unplugged?)";
      break;
    }
    if (got.size() < cfg.ids.size()) {
      ++d.failed_periods;
      std::vector<std::string> names;
      for (std::size_t i = 0; i < cfg.ids.size(); ++i)
        if (!got.count(cfg.ids[i])) names.push_back(cfg.servoName(i));
      const std::string why = "no reply from " + join(names);
      gate.setFault(why);
      if (consecutive_fail == 0) {
        ms::logError("%s: robot stopped", why.c_str());
        node.reject("bus", why);
        node.publishStatus();
      }
      apply(false);  // zeros to every servo that still listens
      if (++consecutive_fail >= cfg.bus_lost_after) {
        exit_reason = "bus lost: " + why + " for " + std::to_string(consecutive_fail) + " periods";
        break;
      }
    } else {
      if (consecutive_fail > 0 && faulted.empty()) {
        ms::logInfo("bus back after %d failed periods", consecutive_fail);
        gate.clearFault();
      }
      consecutive_fail = 0;
      std::vector<int32_t> vel, pos;
      for (std::size_t i = 0; i < cfg.ids.size(); ++i) {
        const Packet& p = got[cfg.ids[i]];
        const auto data = p.data();
        vel.push_back(getS32(&data[0]));
        pos.push_back(getS32(&data[4]));
        if ((p.error() & kAlertBit) && !faulted.count(i)) {
          faulted.insert(i);
          const std::string why = cfg.servoName(i) + ": hardware error: " + d.hardwareErrorOf(i);
          ms::logError("%s: robot stopped until a reset task", why.c_str());
          gate.setFault(why);
          node.reject("bus", why);
          node.publishStatus();
          apply(false);
        }
      }
      odo.update(pos);
      const Twist tb = odo.twist(vel);
      const Pose2& p = odo.pose();
      motionstack::robot_state_t s{};
      s.utime = robotClockUs();
      s.robot = R;
      s.x = p.x;
      s.y = p.y;
      s.theta = p.theta;
      s.vx = std::cos(p.theta) * tb.vx - std::sin(p.theta) * tb.vy;
      s.vy = std::sin(p.theta) * tb.vx + std::cos(p.theta) * tb.vy;
      s.omega = tb.omega;
      s.pan = wrapAngle(odo.pan());
      s.pan_rate = odo.panRate(vel);
      node.publish(state_ch, s);
    }
    ++period;
    // Wait for ACTUATION until the next period.
    next += period_d;
    auto now = Clock::now();
    if (now > next + period_d) {  // fell behind by more than a period: restart the grid
      ++d.overruns;
      next = now;
    }
    while (!ms::stopRequested() && (now = Clock::now()) < next) {
      const int ms_left = static_cast<int>(
          std::chrono::duration_cast<std::chrono::microseconds>(next - now).count() / 1000);
      if (!node.spinOnce(std::max(0, ms_left))) break;
    }
    if (now >= next_status) {
      next_status = now + std::chrono::seconds(1);
      node.publishStatus();
      saveOdometry();
      const long events = d.bus->crcErrors() + d.bus->timeouts() + d.failed_periods;
      if (events != last_logged) {
        last_logged = events;
        ms::logInfo(
            "bus: crc_errors=%ld timeouts=%ld retries=%ld failed_periods=%ld "
            "saturated=%ld overruns=%ld",
            d.bus->crcErrors(), d.bus->timeouts(), d.retries, d.failed_periods, gate.saturated(),
            d.overruns);
      }
    }
  }
  ms::logInfo(
      "bus: crc_errors=%ld timeouts=%ld retries=%ld failed_periods=%ld saturated=%ld "
      "overruns=%ld",
      d.bus->crcErrors(), d.bus->timeouts(), d.retries, d.failed_periods, gate.saturated(),
      d.overruns);
  if (!act_to_write_us.empty()) {
    std::sort(act_to_write_us.begin(), act_to_write_us.end());
    const auto q = [&](double f) {
      return act_to_write_us[static_cast<std::size_t>(f * (act_to_write_us.size() - 1))];
    };
    ms::logInfo("ACTUATION received -> Sync Write sent: n=%zu p50 %.1f us p99 %.1f us",
                act_to_write_us.size(), q(0.5), q(0.99));
  }
  saveOdometry();
  d.stopAndTorqueOff();
  if (!exit_reason.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProg, exit_reason.c_str());
    node.reject("bus", exit_reason);
    node.publishStatus();
    return 1;
  }
  ms::logInfo("stopped: zero velocity, torque off");
  return 0;
}
