// bench_dxl_bus: the driver's bus cycle on a pseudo-terminal at 1 Mbps against
// ms-dxl-emulator (started from the same directory): one Sync Read of Present Velocity +
// Present Position of 3 servos followed by one Sync Write of Goal Velocity, p50 / p99 /
// max over N cycles, next to one LCM hop (publish -> receive in this process) of an
// actuation_t-sized message on an isolated URL. Prints the ratio.
//   build/bin/bench_dxl_bus [N=2000] [BAUD=1000000]
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <thread>
#include <vector>

#include "motionstack/actuation_t.hpp"
#include "ms/bus.h"
#include "ms/dynamixel/bus.h"
#include "ms/dynamixel/control_table.h"
#include "ms/lcm_url.h"

using namespace ms::dxl;
using Clock = std::chrono::steady_clock;

namespace {
void report(const char* what, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto q = [&](double f) { return us[static_cast<std::size_t>(f * (us.size() - 1))]; };
  std::printf("%-44s n=%zu  p50 %8.1f us  p99 %8.1f us  max %8.1f us\n", what, us.size(), q(0.5),
              q(0.99), us.back());
}
double p50(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 2000;
  const int baud = argc > 2 ? std::atoi(argv[2]) : 1000000;
  std::string self(argv[0]);
  const std::string dir =
      self.find('/') == std::string::npos ? "." : self.substr(0, self.rfind('/'));
  const std::string link = "/tmp/bench_dxl_bus." + std::to_string(getpid());
  const pid_t emu = fork();
  if (emu == 0) {
    const std::string exe = dir + "/ms-dxl-emulator";
    const std::string b = std::to_string(baud);
    execl(exe.c_str(), exe.c_str(), "--link", link.c_str(), "--baud", b.c_str(), "--model", "omni3",
          static_cast<char*>(nullptr));
    std::perror("exec ms-dxl-emulator");
    _exit(127);
  }
  for (int i = 0; i < 200 && access(link.c_str(), F_OK) != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  SerialPort port;
  std::string err;
  if (!port.open(link, baud, &err)) {
    std::fprintf(stderr, "bench_dxl_bus: %s\n", err.c_str());
    kill(emu, SIGTERM);
    return 1;
  }
  Bus bus(&port, 20);
  const std::vector<uint8_t> ids = {1, 2, 3};
  for (uint8_t id : ids) {
    bus.write(id, addr::kOperatingMode, {kVelocityMode});
    bus.write(id, addr::kTorqueEnable, {1});
  }
  std::vector<double> cycle, read_only;
  int missing = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const auto got = bus.syncRead(addr::kPresentVelocity, 8, ids);
    const auto t1 = Clock::now();
    std::vector<std::vector<uint8_t>> data;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      std::vector<uint8_t> d;
      putU32(&d, static_cast<uint32_t>((i % 100) - 50));
      data.push_back(d);
    }
    bus.syncWrite(addr::kGoalVelocity, 4, ids, data);
    const auto t2 = Clock::now();
    if (got.size() != ids.size()) ++missing;
    read_only.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    cycle.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
  }
  kill(emu, SIGTERM);
  waitpid(emu, nullptr, 0);
  // Bytes on the wire per cycle and their transmission time at this baud (a pty has none).
  const double wire_bytes = 14 + 3 * 19 + 24;  // Sync Read + 3 status packets + Sync Write
  std::printf("bench_dxl_bus: %d cycles at %d baud on a pty, %d with a missing reply\n", n, baud,
              missing);
  report("Sync Read (3 x 8 bytes) round trip", read_only);
  report("Sync Read + Sync Write (driver bus cycle)", cycle);
  std::printf("%-44s %8.1f us (10 bits per byte, %g bytes)\n", "same bytes on a real 1 Mbps bus",
              wire_bytes * 10 * 1e6 / baud, wire_bytes);

  // One LCM hop of an actuation_t in this process.
  ms::Bus lc(ms::udpmUrl(ms::kDefaultGroup, ms::isolatedPort()));  // placed, as every module
  if (!lc.good()) return 1;
  std::vector<double> hop;
  Clock::time_point sent;
  auto* s = lc.subscribeFunction(
      "BENCH.ACTUATION",
      +[](const lcm::ReceiveBuffer*, const std::string&, std::vector<double>* h) {
        h->push_back(0);
      },
      &hop);
  (void)s;
  std::vector<double> hop_us;
  motionstack::actuation_t a{};
  a.robot = "bench";
  for (int i = 0; i < n; ++i) {
    const std::size_t before = hop.size();
    sent = Clock::now();
    lc.publish("BENCH.ACTUATION", &a);
    while (hop.size() == before) lc.handleTimeout(100);
    hop_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - sent).count());
  }
  report("one LCM hop (actuation_t, loopback)", hop_us);
  std::printf("ratio bus cycle / LCM hop (p50): %.1f\n", p50(cycle) / p50(hop_us));
  return 0;
}
