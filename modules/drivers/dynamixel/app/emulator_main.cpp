// ms-dxl-emulator: a bus of X-series servos behind a pseudo-terminal, for testing
// ms-dxl-base (and any DYNAMIXEL Protocol 2.0 software) without hardware.
//
// Prints the device path ("ms-dxl-emulator: 3 servos ... on /dev/pts/N") or makes a symlink
// (--link PATH). Answers Ping, Read, Write, Sync Read, Sync Write and Reboot (see
// servo_sim.h), moves first-order motors in real time and, given the base's params file,
// integrates the true pose of the base from the wheel motion. Traffic at a baud rate other
// than --baud (the rate the other side set on the pty) is not understood, as on a real bus.
// Faults: --drop / --corrupt / --delay a fraction of replies, --dead-id (after
// --dead-after-s), --hw-error ID:BITS (after --hw-error-after-s), --close-after-s.
// --state-file FILE is rewritten every 50 ms and at exit (pose, per-servo torque / goal /
// present velocity, cycles = Sync Reads naming every servo, fault counters).
#include <pty.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "ms/cli.h"
#include "ms/dynamixel/base_config.h"
#include "ms/dynamixel/control_table.h"
#include "ms/dynamixel/serial.h"
#include "ms/dynamixel/servo_sim.h"
#include "ms/node.h"

using namespace ms::dxl;
using Clock = std::chrono::steady_clock;

namespace {

struct Faults {
  double drop = 0, corrupt = 0, delay = 0, delay_ms = 50;
  int dead_id = -1;
  double dead_after_s = 0;
  int hw_id = -1;
  uint8_t hw_bits = 0;
  double hw_after_s = 0;
  double close_after_s = -1;
  // The same triggers counted in Sync Reads received (periods of the driver), which do
  // not depend on how fast the machine starts the other processes.
  long dead_after_cycles = -1, hw_after_cycles = -1, close_after_cycles = -1;
  bool due(double after_s, long after_cycles, double t, long cycles) const {
    return after_cycles >= 0 ? cycles >= after_cycles : t >= after_s;
  }
};

struct Pending {
  Clock::time_point due;
  std::vector<uint8_t> bytes;
};

uint8_t parseHwBits(const std::string& s) {
  if (s == "overload") return kHwOverload;
  if (s == "overheating") return kHwOverheating;
  if (s == "voltage") return kHwInputVoltage;
  if (s == "encoder") return kHwMotorEncoder;
  if (s == "shock") return kHwElectricalShock;
  const int v = std::stoi(s, nullptr, 0);
  if (v <= 0 || v > 255) throw std::invalid_argument("bad bits");
  return static_cast<uint8_t>(v);
}

}  // namespace

int main(int argc, char** argv) {
  ms::Cli cli("ms-dxl-emulator",
              "Emulated DYNAMIXEL X-series servos on a pseudo-terminal (see the source header).");
  cli.omit({"--lcm-url", "--robot"});  // not used: not offered
  std::string ids_s, link, state_file, hw_error, model_s;
  int baud = -1, model_number = 1030, velocity_limit = 230, seed = 1;
  double tau = 0.03;
  Faults f;
  cli.option("--ids", "1,2,3", "servo ids (default: the params file's, else 1,2,3)", &ids_s);
  cli.option("--model", "omni3|diffdrive|cart_pan", "base model (default: the params file's)",
             &model_s);
  cli.option("--baud", "N", "the bus rate (default: the params file's, else 57600)", &baud);
  cli.option("--model-number", "N", "model number the servos report (1030 = XM430-W210)",
             &model_number);
  cli.option("--velocity-limit", "UNITS", "Velocity Limit register, 0.229 rpm units (230)",
             &velocity_limit);
  cli.option("--tau", "S", "motor velocity time constant (0.03 s)", &tau);
  cli.option("--link", "PATH", "make PATH a symlink to the pty (replaces an old symlink)", &link);
  cli.option("--state-file", "FILE", "write the emulator's state here every 50 ms", &state_file);
  cli.option("--drop", "FRACTION", "replies not sent", &f.drop);
  cli.option("--corrupt", "FRACTION", "replies sent with a wrong CRC", &f.corrupt);
  cli.option("--delay", "FRACTION", "replies sent late", &f.delay);
  cli.option("--delay-ms", "MS", "how late (50)", &f.delay_ms);
  cli.option("--dead-id", "ID", "this servo stops answering", &f.dead_id);
  cli.option("--dead-after-s", "S", "... after S seconds (0)", &f.dead_after_s);
  cli.option("--hw-error", "ID:BITS",
             "hardware error (overload, overheating, voltage, encoder, "
             "shock or a number) on servo ID",
             &hw_error);
  cli.option("--hw-error-after-s", "S", "... after S seconds (0)", &f.hw_after_s);
  cli.option("--close-after-s", "S", "close the port after S seconds and exit", &f.close_after_s);
  int dead_c = -1, hw_c = -1, close_c = -1;
  cli.option("--dead-after-cycles", "N", "... after N Sync Reads instead", &dead_c);
  cli.option("--hw-error-after-cycles", "N", "... after N Sync Reads instead", &hw_c);
  cli.option("--close-after-cycles", "N", "... after N Sync Reads instead", &close_c);
  cli.option("--seed", "N", "fault random seed (1)", &seed);
  cli.parse(argc, argv);
  f.dead_after_cycles = dead_c;
  f.hw_after_cycles = hw_c;
  f.close_after_cycles = close_c;

  BaseConfig cfg;
  bool have_base = false;
  try {
    if (!cli.params.empty()) {
      cfg = BaseConfig::fromParams(ms::Params::load(cli.params), model_s);
      have_base = true;
    } else {
      cfg = BaseConfig::defaults(model_s.empty() ? BaseModel::Omni3 : parseModel(model_s));
      have_base = !model_s.empty();
    }
    if (!ids_s.empty()) cfg.ids = parseIds(ids_s);
    if (have_base) cfg.check();
    if (!hw_error.empty()) {
      const auto c = hw_error.find(':');
      if (c == std::string::npos) throw std::invalid_argument("--hw-error needs ID:BITS");
      f.hw_id = std::stoi(hw_error.substr(0, c));
      f.hw_bits = parseHwBits(hw_error.substr(c + 1));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ms-dxl-emulator: %s\n", e.what());
    return 2;
  }
  if (baud < 0) baud = cfg.baud;
  const unsigned want_speed = baudConstant(baud);
  if (!want_speed) {
    std::fprintf(stderr, "ms-dxl-emulator: --baud %d is not supported (%s)\n", baud,
                 dynamixelBauds().c_str());
    return 2;
  }

  int master = -1, slave = -1;
  char name[256] = {0};
  if (openpty(&master, &slave, name, nullptr, nullptr) != 0) {
    std::perror("ms-dxl-emulator: openpty");
    return 1;
  }
  {
    SerialPort s;  // raw mode on the slave before anyone writes (no echo, no line editing)
    std::string err;
    if (!s.adopt(slave, baud, false, &err)) {
      std::fprintf(stderr, "ms-dxl-emulator: %s\n", err.c_str());
      return 1;
    }
  }
  SerialPort port;
  std::string err;
  if (!port.adopt(master, baud, true, &err)) {
    std::fprintf(stderr, "ms-dxl-emulator: %s\n", err.c_str());
    return 1;
  }
  if (!link.empty()) {
    ::unlink(link.c_str());
    if (::symlink(name, link.c_str()) != 0) {
      std::fprintf(stderr, "ms-dxl-emulator: cannot create symlink %s: %s\n", link.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }

  ServoConfig sc;
  sc.model_number = static_cast<uint16_t>(model_number);
  sc.velocity_limit = static_cast<uint32_t>(velocity_limit);
  sc.tau_s = tau;
  ServoBusSim bus(cfg.ids, sc);
  std::printf("ms-dxl-emulator: %zu servos (%s, model %d) at %d baud on %s%s%s\n", cfg.ids.size(),
              modelName(sc.model_number).c_str(), model_number, baud, name,
              link.empty() ? "" : " -> ", link.c_str());
  std::fflush(stdout);

  ms::installStopHandlers();
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> uni(0, 1);
  Parser parser;
  std::deque<Pending> pending;
  long dropped = 0, corrupted = 0, delayed = 0, wrong_baud_bytes = 0, crc_bad_in = 0;
  long last_nonzero_cycle = -1, zero_since_cycle = -1, dead_cycle = -1, hw_cycle = -1;
  Pose2 pose;
  double pan = 0;
  const auto t0 = Clock::now();
  auto last = t0;
  auto next_state = t0;
  bool dead_applied = false, hw_applied = false;

  auto writeState = [&](double t) {
    if (state_file.empty()) return;
    std::ostringstream o;
    o.precision(9);
    o << "time_s " << t << "\n";
    o << "pose " << pose.x << " " << pose.y << " " << pose.theta << "\n";
    o << "pan " << pan << "\n";
    o << "cycles " << bus.syncReads() << "\n";
    o << "sync_writes " << bus.syncWrites() << "\n";
    o << "last_nonzero_cycle " << last_nonzero_cycle << "\n";
    o << "zero_since_cycle " << zero_since_cycle << "\n";
    o << "dead_cycle " << dead_cycle << "\nhw_error_cycle " << hw_cycle << "\n";
    o << "dropped " << dropped << "\ncorrupted " << corrupted << "\ndelayed " << delayed << "\n";
    o << "wrong_baud_bytes " << wrong_baud_bytes << "\ncrc_errors_in " << crc_bad_in << "\n";
    for (auto& s : bus.servos())
      o << "servo " << int(s.id()) << " " << int(s.torque()) << " " << s.goalVelocity() << " "
        << static_cast<int32_t>(s.reg32(addr::kPresentVelocity)) << " " << int(s.hardwareError())
        << "\n";
    const std::string tmp = state_file + ".tmp";
    {
      std::ofstream out(tmp);
      out << o.str();
    }
    std::rename(tmp.c_str(), state_file.c_str());
  };

  auto flush = [&](Clock::time_point when) {
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->due <= when) {
        port.writeAll(it->bytes);
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
  };
  std::vector<uint8_t> in;
  int rc = 0;
  while (!ms::stopRequested()) {
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - t0).count();
    if (f.dead_id >= 0 && !dead_applied &&
        f.due(f.dead_after_s, f.dead_after_cycles, t, bus.syncReads())) {
      bus.setDead(static_cast<uint8_t>(f.dead_id), true);
      dead_applied = true;
      dead_cycle = bus.syncReads();
      std::printf("ms-dxl-emulator: servo %d stops answering (t=%.2f s)\n", f.dead_id, t);
      std::fflush(stdout);
    }
    if (f.hw_id >= 0 && !hw_applied && f.due(f.hw_after_s, f.hw_after_cycles, t, bus.syncReads())) {
      if (ServoSim* s = bus.servo(static_cast<uint8_t>(f.hw_id))) s->setHardwareError(f.hw_bits);
      hw_applied = true;
      hw_cycle = bus.syncReads();
      std::printf("ms-dxl-emulator: servo %d hardware error %s (t=%.2f s)\n", f.hw_id,
                  hardwareErrorNames(f.hw_bits).c_str(), t);
      std::fflush(stdout);
    }
    if ((f.close_after_s >= 0 || f.close_after_cycles >= 0) &&
        f.due(f.close_after_s, f.close_after_cycles, t, bus.syncReads())) {
      std::printf("ms-dxl-emulator: closing the port (t=%.2f s)\n", t);
      std::fflush(stdout);
      break;
    }
    // Physics in steps of at most 1 ms; the true pose from the wheels.
    double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    while (dt > 1e-9) {
      const double h = std::min(dt, 0.001);
      dt -= h;
      bus.step(h);
      if (have_base) {
        const int nw = cfg.geometry.wheels();
        std::vector<double> w(static_cast<std::size_t>(nw));
        for (int i = 0; i < nw; ++i) w[i] = cfg.directions[i] * bus.servo(cfg.ids[i])->velocity();
        pose = integrate(pose, forward(cfg.geometry, w), h);
        if (cfg.geometry.hasPan())
          pan = cfg.directions[2] * bus.servo(cfg.ids[2])->position() / cfg.geometry.pan_ratio;
      }
    }
    // Replies that are due.
    flush(now);
    if (now >= next_state) {
      writeState(t);
      next_state = now + std::chrono::milliseconds(50);
    }
    in.clear();
    const int n = port.readSome(&in, 1);
    if (n < 0) {
      // The other side closed the pty; our own slave descriptor keeps it alive, so this
      // only happens on a real error.
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    if (n == 0) continue;
    termios tio{};
    if (tcgetattr(slave, &tio) == 0 && cfgetospeed(&tio) != want_speed) {
      wrong_baud_bytes += n;  // framing errors on a real bus: nothing is understood
      continue;
    }
    parser.feed(in);
    Packet inst;
    while (parser.next(&inst)) {
      if (inst.instruction == kStatus) continue;
      const auto replies = bus.handle(inst);
      if (inst.instruction == kSyncWrite) {
        bool nonzero = false;
        // Over the servos that still listen (a dead one keeps its last goal).
        for (auto& s : bus.servos())
          nonzero = nonzero || (!bus.dead(s.id()) && s.goalVelocity() != 0);
        if (nonzero) {
          last_nonzero_cycle = bus.syncReads();
          zero_since_cycle = -1;
        } else if (zero_since_cycle < 0) {
          zero_since_cycle = bus.syncReads();
        }
      }
      for (auto r : replies) {
        const double u = uni(rng);
        if (u < f.drop) {
          ++dropped;
          continue;
        }
        Pending p{Clock::now(), r};
        if (u < f.drop + f.corrupt) {
          p.bytes.back() ^= 0xA5;
          ++corrupted;
        } else if (u < f.drop + f.corrupt + f.delay) {
          p.due += std::chrono::microseconds(static_cast<long>(f.delay_ms * 1000));
          ++delayed;
        }
        pending.push_back(p);
      }
    }
    crc_bad_in = parser.crcErrors();
    flush(Clock::now());
  }
  const double t = std::chrono::duration<double>(Clock::now() - t0).count();
  writeState(t);
  port.close();
  ::close(slave);
  if (!link.empty()) ::unlink(link.c_str());
  return rc;
}
