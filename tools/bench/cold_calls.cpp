// bench_cold_calls: what one call costs after the process slept one control period, against
// back to back (tools/bench section 1). On a VM the caches are cold after 20 ms idle, so a
// tick's first syscalls and library calls cost several times their hot figure; this is part
// of the real-time hop cost that a back-to-back ping does not see.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <openssl/hmac.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <vector>

#include "ms/auth.h"
#include "ms/cli.h"

namespace {

double monoUs() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}

// p50 of `call` timed `n` times, each after sleeping `idle_us`.
double p50AfterIdle(const std::function<void()>& call, int idle_us, int n) {
  std::vector<double> d;
  for (int i = 0; i < n; ++i) {
    const timespec ts{idle_us / 1000000, (idle_us % 1000000) * 1000};
    if (idle_us > 0) nanosleep(&ts, nullptr);
    const double t0 = monoUs();
    call();
    d.push_back(monoUs() - t0);
  }
  std::sort(d.begin(), d.end());
  return d[d.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int idle_us = 20000, n = 150;
  ms::Cli cli("bench_cold_calls",
              "p50 of one call after sleeping one control period, and back to back.");
  cli.omit({"--lcm-url", "--robot", "--params"});  // not used: not offered
  cli.option("--idle-us", "US", "sleep before each cold call (default 20000)", &idle_us);
  cli.option("--count", "N", "calls per row and column (default 150)", &n);
  cli.parse(argc, argv);
  if (idle_us < 0 || n <= 0) {
    std::fprintf(stderr, "bench_cold_calls: --idle-us must be >= 0 and --count > 0\n%s",
                 cli.usage().c_str());
    return 2;
  }
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(9);  // discard: nobody listens, the datagram is dropped after routing
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  char payload[100] = {0};
  const ms::auth::Key key{std::vector<uint8_t>(32, 0x5a), ""};
  uint8_t data[131] = {1}, mac[ms::auth::kMacBytes];
  struct Row {
    const char* name;
    std::function<void()> call;
  };
  const std::vector<Row> rows = {
      {"getppid", [] { syscall(SYS_getppid); }},
      {"UDP sendto 100 B",
       [&] {
         if (sendto(s, payload, sizeof payload, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) < 0)
           std::perror("sendto");
       }},
      {"OpenSSL HMAC() one-shot, 131 B",
       [&] {
         unsigned len = sizeof mac;
         HMAC(EVP_sha256(), key.bytes.data(), static_cast<int>(key.bytes.size()), data, sizeof data,
              mac, &len);
       }},
      {"ms::auth::hmac (keyed context), 131 B",
       [&] { ms::auth::hmac(key, data, sizeof data, mac); }},
  };
  std::printf("%-40s %14s %14s\n", "call", "cold_p50_us", "hot_p50_us");
  for (const auto& r : rows)
    std::printf("%-40s %14.1f %14.1f\n", r.name, p50AfterIdle(r.call, idle_us, n),
                p50AfterIdle(r.call, 0, n));
  std::printf("(cold: after sleeping %d us; %d calls each)\n", idle_us, n);
  close(s);
  return 0;
}
