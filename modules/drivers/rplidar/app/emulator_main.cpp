// ms-rplidar-emulator: an RPLIDAR A1/A2 behind a pseudo-terminal. Answers GET_INFO,
// GET_HEALTH, STOP, RESET and SCAN; while scanning it streams 5-byte measurement nodes,
// `--samples` per revolution at `--rpm`, measured by ray casting in the 2-D world of a
// scenario file (`--world`: field walls, cylinders, boxes) from the pose `--pose x,y,theta`
// (or the `pose` line of a file another emulator rewrites, `--pose-file`, e.g.
// ms-dxl-emulator's state file) with the lidar mounted at `--mount x,y,yaw_deg`.
// Noise: `--noise` (m, Gaussian). Faults: `--garbage` (fraction of nodes followed by a
// random byte), `--torn` (fraction of nodes cut to 3 bytes), `--health-error CODE`.
// Angles are clockwise seen from above, as the device reports them.
#include <pty.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "ms/cli.h"
#include "ms/dynamixel/serial.h"
#include "ms/node.h"
#include "ms/rplidar/protocol.h"
#include "ms/rplidar/world2d.h"

using namespace ms::rplidar;
using Clock = std::chrono::steady_clock;

namespace {
bool parse3(const std::string& s, double out[3]) {
  std::stringstream in(s);
  char c1 = 0, c2 = 0;
  return static_cast<bool>(in >> out[0] >> c1 >> out[1] >> c2 >> out[2]) && c1 == ',' && c2 == ',';
}
bool readPoseFile(const std::string& f, double pose[3]) {
  std::ifstream in(f);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string k;
    l >> k;
    if (k == "pose") return static_cast<bool>(l >> pose[0] >> pose[1] >> pose[2]);
  }
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-rplidar-emulator",
              "Emulated RPLIDAR A1/A2 on a pseudo-terminal (see the source).");
  cli.omit({"--lcm-url", "--robot", "--params"});  // not used: not offered
  std::string world_file, pose_s = "0,0,0", pose_file, mount_s = "0,0,0", link;
  int baud = 115200, samples = 200, seed = 1, health_error = 0;
  double rpm = 600, noise = 0, garbage = 0, torn = 0, max_range = 12.0;
  cli.option("--world", "SCENARIO", "scenario file whose field walls and obstacles are seen",
             &world_file);
  cli.option("--pose", "X,Y,THETA", "robot pose (0,0,0)", &pose_s);
  cli.option("--pose-file", "FILE", "read the pose from the 'pose x y theta' line of FILE",
             &pose_file);
  cli.option("--mount", "X,Y,YAW_DEG", "lidar in the body frame (0,0,0)", &mount_s);
  cli.option("--link", "PATH", "make PATH a symlink to the pty", &link);
  cli.option("--baud", "N", "115200 (A1/A2)", &baud);
  cli.option("--rpm", "RPM", "revolutions per minute (600)", &rpm);
  cli.option("--samples", "N", "measurements per revolution (200)", &samples);
  cli.option("--max-range", "M", "no return beyond (12 m)", &max_range);
  cli.option("--noise", "M", "Gaussian range noise std (0)", &noise);
  cli.option("--garbage", "FRACTION", "nodes followed by a random byte", &garbage);
  cli.option("--torn", "FRACTION", "nodes cut to 3 bytes", &torn);
  cli.option("--health-error", "CODE", "GET_HEALTH reports error CODE (0 = good)", &health_error);
  cli.option("--seed", "N", "noise and fault seed (1)", &seed);
  bool motor_ctrl = false;
  cli.flag("--motor-ctrl",
           "an A2/A3 whose accessory board sets the motor speed: answers GET_ACC_BOARD_FLAG "
           "with the motor-control bit and measures only while SET_MOTOR_PWM > 0 (each PWM "
           "received is printed as 'motor pwm N')",
           &motor_ctrl);
  cli.parse(argc, argv);

  World2D world;
  double pose[3], mount[3];
  try {
    if (!world_file.empty()) world = World2D::fromScenario(world_file);
    if (!parse3(pose_s, pose)) throw std::invalid_argument("--pose needs X,Y,THETA");
    if (!parse3(mount_s, mount)) throw std::invalid_argument("--mount needs X,Y,YAW_DEG");
    if (samples < 8 || samples > 8000 || !(rpm > 0))
      throw std::invalid_argument("bad --samples/--rpm");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ms-rplidar-emulator: %s\n", e.what());
    return 2;
  }
  mount[2] *= M_PI / 180;

  int master = -1, slave = -1;
  char name[256] = {0};
  if (openpty(&master, &slave, name, nullptr, nullptr) != 0) {
    std::perror("ms-rplidar-emulator: openpty");
    return 1;
  }
  ms::dxl::SerialPort sl, port;
  std::string err;
  if (!sl.adopt(slave, baud, false, &err) || !port.adopt(master, baud, true, &err)) {
    std::fprintf(stderr, "ms-rplidar-emulator: %s\n", err.c_str());
    return 1;
  }
  if (!link.empty()) {
    ::unlink(link.c_str());
    if (::symlink(name, link.c_str()) != 0) {
      std::fprintf(stderr, "ms-rplidar-emulator: cannot create symlink %s: %s\n", link.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  std::printf("ms-rplidar-emulator: %zu circles, %zu segments, %d samples at %.0f rpm on %s%s%s\n",
              world.circles.size(), world.segments.size(), samples, rpm, name,
              link.empty() ? "" : " -> ", link.c_str());
  std::fflush(stdout);

  ms::installStopHandlers();
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  RequestParser req;
  bool scanning = false;
  int pwm = 0;  // --motor-ctrl: the head spins only while PWM > 0
  long sample = 0;
  auto scan_t0 = Clock::now();
  const double dt_sample = 60.0 / rpm / samples;
  std::vector<uint8_t> in;
  while (!ms::stopRequested()) {
    in.clear();
    if (port.readSome(&in, 1) < 0) break;
    if (!in.empty()) req.feed(in.data(), in.size());
    uint8_t cmd;
    std::vector<uint8_t> payload;
    while (req.next(&cmd, &payload)) {
      if (cmd == kStop || cmd == kReset) {
        scanning = false;
      } else if (cmd == kGetAccBoardFlag) {
        if (!motor_ctrl || payload.size() != 4) continue;  // an A1 does not answer
        auto out = encodeDescriptor({4, 0, kAnsAccBoardFlag});
        const uint8_t f[4] = {static_cast<uint8_t>(kAccBoardMotorCtrl), 0, 0, 0};
        out.insert(out.end(), f, f + 4);
        port.writeAll(out);
      } else if (cmd == kSetMotorPwm) {
        if (!motor_ctrl || payload.size() != 2) continue;
        pwm = payload[0] | (payload[1] << 8);
        std::printf("motor pwm %d\n", pwm);
        std::fflush(stdout);
      } else if (cmd == kGetInfo) {
        DeviceInfo info;
        info.model = 0x18;  // A1M8
        info.firmware_major = 1;
        info.firmware_minor = 29;
        info.hardware = 7;
        for (int i = 0; i < 16; ++i) info.serial[i] = static_cast<uint8_t>(0xA0 + i);
        auto out = encodeDescriptor({20, 0, kAnsDevInfo});
        const auto d = encodeInfo(info);
        out.insert(out.end(), d.begin(), d.end());
        port.writeAll(out);
      } else if (cmd == kGetHealth) {
        Health h;
        h.status = health_error ? kHealthError : kHealthGood;
        h.error_code = static_cast<uint16_t>(health_error);
        auto out = encodeDescriptor({3, 0, kAnsDevHealth});
        const auto d = encodeHealth(h);
        out.insert(out.end(), d.begin(), d.end());
        port.writeAll(out);
      } else if (cmd == kScan || cmd == kForceScan) {
        if (health_error) continue;  // a device in protection stop does not scan
        port.writeAll(encodeDescriptor({5, 1, kAnsMeasurement}));
        scanning = true;
        sample = 0;
        scan_t0 = Clock::now();
      }
    }
    if (!scanning || (motor_ctrl && pwm == 0)) {
      scan_t0 = Clock::now();  // a head that does not spin measures nothing
      sample = 0;
      continue;
    }
    // Emit every sample that is due by now.
    const double t = std::chrono::duration<double>(Clock::now() - scan_t0).count();
    std::vector<uint8_t> out;
    while (sample * dt_sample <= t) {
      const long k = sample % samples;
      if (k == 0 && !pose_file.empty()) readPoseFile(pose_file, pose);
      Node n;
      n.start = k == 0;
      n.angle_deg = 360.0 * k / samples;
      // The lidar's position and the beam direction in the world (angle clockwise).
      const double c = std::cos(pose[2]), s = std::sin(pose[2]);
      const double lx = pose[0] + c * mount[0] - s * mount[1];
      const double ly = pose[1] + s * mount[0] + c * mount[1];
      const double a = pose[2] + mount[2] - n.angle_deg * M_PI / 180;
      double r = world.cast(lx, ly, a, max_range);
      if (r >= 0 && noise > 0) r = std::max(0.0, r + noise * gauss(rng));
      if (r > 0) {
        n.distance_mm = r * 1000;
        n.quality = 47;
      }
      const auto b = encodeNode(n);
      const double u = uni(rng);
      if (u < torn) {
        out.insert(out.end(), b.begin(), b.begin() + 3);
      } else {
        out.insert(out.end(), b.begin(), b.end());
        if (u < torn + garbage) out.push_back(static_cast<uint8_t>(rng() & 0xFF));
      }
      ++sample;
    }
    if (!out.empty()) port.writeAll(out);  // a full buffer (nobody reading) drops the rest
  }
  port.close();
  ::close(slave);
  if (!link.empty()) ::unlink(link.c_str());
  return 0;
}
