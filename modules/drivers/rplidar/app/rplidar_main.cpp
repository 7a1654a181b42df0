// ms-rplidar: Slamtec RPLIDAR A1/A2 -> <robot>.SCAN in the body frame (the simulator's
// omni3 scan layout, see scan.h). Start-up: motor on (DTR cleared; a pty has no modem
// lines, which is ignored), STOP, GET_HEALTH (an error status: one line, exit 1), GET_INFO
// (printed), SCAN. The newest complete revolution is published for every <robot>.STATE
// stamped with that STATE's utime (so the stack's exact-mode synchronizers pair them, as
// with the simulator); a revolution older than max_age_s is not published (the stack then
// waits and the arbiter's watchdog stops the robot). No data for 1 s -> the scan is
// restarted; after 3 restarts "lidar lost", exit 1. Bad nodes (sync / check bits) are
// counted and skipped. SIGINT/SIGTERM -> STOP, motor off (PWM 0 and DTR), exit 0.
#include <poll.h>
#include <sys/ioctl.h>

#include <chrono>
#include <cstdio>

#include "motionstack/range_scan_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/cli.h"
#include "ms/dynamixel/serial.h"
#include "ms/module.h"
#include "ms/node.h"
#include "ms/rplidar/protocol.h"
#include "ms/rplidar/scan.h"

using namespace ms::rplidar;
using Clock = std::chrono::steady_clock;

namespace {
const char* kProg = "ms-rplidar";

// Reads a descriptor of `type` announcing `len` bytes and, for a single response, those
// bytes (`stream`: the bytes after the descriptor that already arrived) within timeout_ms.
bool readResponse(ms::dxl::SerialPort& port, uint8_t type, std::size_t len,
                  std::vector<uint8_t>* data, int timeout_ms, bool stream = false) {
  std::vector<uint8_t> buf;
  const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < end) {
    // Find A5 5A.
    std::size_t i = 0;
    while (i + 1 < buf.size() && !(buf[i] == kSyncByte && buf[i + 1] == kSyncByte2)) ++i;
    if (i > 0) buf.erase(buf.begin(), buf.begin() + static_cast<long>(std::min(i, buf.size() - 1)));
    const std::size_t need = 7 + (stream ? 0 : len);
    if (buf.size() >= need) {
      Descriptor d;
      if (decodeDescriptor(buf.data(), &d) && d.type == type && d.length == len) {
        data->assign(buf.begin() + 7, stream ? buf.end() : buf.begin() + static_cast<long>(need));
        return true;
      }
      buf.erase(buf.begin());
      continue;
    }
    const int left = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count());
    if (port.readSome(&buf, std::max(1, left)) < 0) return false;
  }
  return false;
}

void motor(ms::dxl::SerialPort& port, bool on) {
  int dtr = TIOCM_DTR;  // A1/A2 USB adapters: DTR set stops the motor
  ioctl(port.fd(), on ? TIOCMBIC : TIOCMBIS, &dtr);
}
}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli(kProg, "Slamtec RPLIDAR A1/A2 driver: <robot>.SCAN for every <robot>.STATE.");
  std::string port_s;
  int baud = 0;
  cli.option("--port", "DEVICE", "serial device (default: the params file's, /dev/ttyUSB1)",
             &port_s);
  cli.option("--baud", "N", "115200 (A1/A2), 256000 (A3)", &baud);
  cli.parse(argc, argv);
  ms::setLogName(kProg);

  ScanConfig sc;
  std::string port_name = "/dev/ttyUSB1";
  int rate = 115200;
  double max_age_s = 0.5;
  int motor_pwm = kDefaultMotorPwm;
  if (!ms::loadModuleParams(kProg, [&] {
        if (cli.params.empty()) return;
        const ms::Params p = ms::Params::load(cli.params);
        p.requireOnly({"port", "baud", "max_age_s", "motor_pwm", "scan"});
        port_name = p.get<std::string>("port", port_name);
        rate = p.get<int>("baud", rate);
        max_age_s = p.get<double>("max_age_s", max_age_s);
        motor_pwm = p.get<int>("motor_pwm", motor_pwm);
        if (motor_pwm < 1 || motor_pwm > 1023) p.fail("motor_pwm", "must be in [1, 1023]");
        if (p.has("scan")) sc = ScanConfig::fromParams(p["scan"]);
      }))
    return 2;
  if (!port_s.empty()) port_name = port_s;
  if (baud) rate = baud;

  ms::dxl::SerialPort port;
  std::string err;
  if (!port.open(port_name, rate, &err)) {
    std::fprintf(stderr, "%s: %s\n", kProg, err.c_str());
    return 1;
  }
  motor(port, true);
  port.writeAll(request(kStop));
  port.drainInput();
  std::vector<uint8_t> data;
  // A2/A3: the accessory board sets the motor speed (an A1 does not answer: DTR does it).
  bool pwm_motor = false;
  port.writeAll(request(kGetAccBoardFlag, {0, 0, 0, 0}));
  if (readResponse(port, kAnsAccBoardFlag, 4, &data, 300)) {
    const uint32_t flags = static_cast<uint32_t>(data[0]) | (static_cast<uint32_t>(data[1]) << 8) |
                           (static_cast<uint32_t>(data[2]) << 16) |
                           (static_cast<uint32_t>(data[3]) << 24);
    pwm_motor = flags & kAccBoardMotorCtrl;
  }
  auto motorOff = [&] {
    if (pwm_motor) port.writeAll(motorPwmRequest(0));
    motor(port, false);
  };
  if (pwm_motor) {
    port.writeAll(motorPwmRequest(static_cast<uint16_t>(motor_pwm)));
    ms::logInfo("motor speed set by the accessory board: PWM %d", motor_pwm);
  }
  port.writeAll(request(kGetHealth));
  if (!readResponse(port, kAnsDevHealth, 3, &data, 1000)) {
    std::fprintf(stderr, "%s: no answer to GET_HEALTH on %s at %d baud (power, cable, --baud)\n",
                 kProg, port_name.c_str(), rate);
    return 1;
  }
  const Health h = decodeHealth(data.data());
  if (h.status == kHealthError) {
    std::fprintf(stderr, "%s: lidar health error (code 0x%04X): power-cycle it\n", kProg,
                 h.error_code);
    motorOff();
    return 1;
  }
  if (h.status == kHealthWarning) ms::logWarn("lidar health warning (code 0x%04X)", h.error_code);
  port.writeAll(request(kGetInfo));
  if (readResponse(port, kAnsDevInfo, 20, &data, 1000)) {
    const DeviceInfo i = decodeInfo(data.data());
    ms::logInfo("RPLIDAR model 0x%02X firmware %u.%02u hardware %u serial %s", i.model,
                i.firmware_major, i.firmware_minor, i.hardware, i.serialHex().c_str());
  }

  ms::installStopHandlers();
  ms::Node node(cli.lcm_url, kProg);
  const std::string& R = cli.robot;
  if (!ms::startModuleNode(node, R)) return 1;
  NodeStream stream;
  Revolutions revs;
  BodyScan latest;
  Clock::time_point latest_t{};
  bool have = false;
  long published = 0, stale = 0;
  const std::string scan_ch = ms::channel(R, "SCAN");
  node.subscribe<motionstack::robot_state_t>(
      ms::channel(R, "STATE"), [&](const motionstack::robot_state_t& s, const std::string&) {
        if (!have || std::chrono::duration<double>(Clock::now() - latest_t).count() > max_age_s) {
          ++stale;
          return;
        }
        motionstack::range_scan_t m;
        m.utime = s.utime;
        m.robot = R;
        m.n = static_cast<int32_t>(latest.angles.size());
        m.angles = latest.angles;
        m.ranges = latest.ranges;
        m.cone_half_angle = 0;
        m.min_range = 0;
        m.max_range = sc.max_range;
        m.origin_radius = sc.origin_radius;
        node.publish(scan_ch, m);
        ++published;
      });

  auto startScan = [&] {
    port.writeAll(request(kScan));
    std::vector<uint8_t> first;
    const bool ok = readResponse(port, kAnsMeasurement, 5, &first, 1000, true);
    stream.clear();
    stream.feed(first.data(), first.size());
    return ok;
  };
  if (!startScan()) {
    std::fprintf(stderr, "%s: SCAN not acknowledged on %s\n", kProg, port_name.c_str());
    return 1;
  }
  int restarts = 0;
  auto last_data = Clock::now();
  auto next_log = Clock::now() + std::chrono::seconds(1);
  std::string exit_reason;
  std::vector<uint8_t> in;
  while (!ms::stopRequested()) {
    pollfd fds[2] = {{port.fd(), POLLIN, 0}, {node.lcm().getFileno(), POLLIN, 0}};
    if (poll(fds, 2, 50) < 0 && errno != EINTR) break;
    if (fds[1].revents & POLLIN) node.spinOnce(0);
    if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
      exit_reason = "lidar lost: " + port_name + " closed";
      break;
    }
    if (fds[0].revents & POLLIN) {
      in.clear();
      if (port.readSome(&in, 0) < 0) {
        exit_reason = "lidar lost: " + port_name + " closed";
        break;
      }
      if (!in.empty()) last_data = Clock::now();
      stream.feed(in.data(), in.size());
      Node n;
      while (stream.next(&n)) {
        if (revs.push(n)) {
          latest = toBodyScan(revs.take(), sc);
          latest_t = Clock::now();
          have = true;
        }
      }
    }
    const auto now = Clock::now();
    if (now - last_data > std::chrono::seconds(1)) {
      if (++restarts > 3) {
        exit_reason = "lidar lost: no data for 1 s after 3 scan restarts";
        break;
      }
      ms::logWarn("no data for 1 s: restarting the scan (%d)", restarts);
      port.writeAll(request(kStop));
      port.drainInput();
      startScan();
      last_data = Clock::now();
    }
    if (now >= next_log) {
      next_log = now + std::chrono::seconds(10);
      node.publishStatus();
      ms::logInfo("revolutions=%ld bad_bytes=%ld scans_published=%ld stale=%ld", revs.completed(),
                  stream.bad(), published, stale);
    }
  }
  ms::logInfo("revolutions=%ld bad_bytes=%ld scans_published=%ld stale=%ld", revs.completed(),
              stream.bad(), published, stale);
  port.writeAll(request(kStop));
  motorOff();
  if (!exit_reason.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProg, exit_reason.c_str());
    node.reject("lidar", exit_reason);
    node.publishStatus();
    return 1;
  }
  return 0;
}
