// ms-lcm-ping: the transport baseline. `pong` echoes every ping; `ping` measures one-hop
// and round-trip latency (p50/p99/max) and loss for a set of message sizes, and with
// --max-rate the highest lossless rate for small messages. `relay` processes between them
// make a chain of trivial LCM processes: ping -> PING -> relay --in PING --out R1 -> ... ->
// pong --in R3 measures the chain's latency, the transport floor of a stack whose control
// path has as many hops (tools/bench section 3).
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>
#include <vector>

#include "motionstack/ping_t.hpp"
#include "ms/cli.h"
#include "ms/node.h"

namespace {

long g_send_failures = 0;  // publish() errors (e.g. ENOBUFS on a full socket buffer)

int64_t monoUs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

struct Result {
  int size = 0;
  long sent = 0, received = 0;
  std::vector<double> hop_us, rtt_us;
};

double pct(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

// Where the single PONG subscription delivers echoes for the size being measured.
struct Collector {
  Result* r = nullptr;
  std::vector<bool> seen;
  bool pong_up = false;
};

// Sends `count` pings of `size` bytes at `rate` Hz (0 = back to back, one in flight),
// collecting echoes until `drain_s` after the last send.
Result runSize(ms::Node& node, Collector& col, int size, long count, double rate, double drain_s) {
  Result r;
  r.size = size;
  col.seen.assign(count, false);
  col.r = &r;
  motionstack::ping_t p;
  p.size = size;
  p.payload.assign(size, 0x5a);
  p.recv_utime = 0;
  const int64_t period = rate > 0 ? static_cast<int64_t>(1e6 / rate) : 0;
  int64_t next = monoUs();
  for (long i = 0; i < count && !ms::stopRequested(); ++i) {
    if (period > 0) {
      // Sleep (do not spin: on 2 cores a spinning sender starves the receiver) until the
      // next send instant, handling echoes that arrive meanwhile.
      while (true) {
        const int64_t left = next - monoUs();
        if (left <= 0) break;
        if (left >= 2000) {
          node.spinOnce(static_cast<int>(left / 1000) - 1);
        } else {
          while (node.lcm().handleTimeout(0) > 0) {
          }
          timespec ts{0, static_cast<long>(std::min<int64_t>(left, 200)) * 1000};
          nanosleep(&ts, nullptr);
        }
      }
      next += period;
    }
    p.seq = i;
    p.send_utime = monoUs();
    if (node.publish("PING", p) != 0) ++g_send_failures;
    ++r.sent;
    if (period == 0) {  // one in flight: wait for the echo (or 100 ms)
      const int64_t deadline = monoUs() + 100000;
      while (r.received <= i && monoUs() < deadline) node.spinOnce(10);
    } else {
      while (node.lcm().handleTimeout(0) > 0) {
      }
    }
  }
  const int64_t end = monoUs() + static_cast<int64_t>(drain_s * 1e6);
  while (monoUs() < end && r.received < r.sent) node.spinOnce(10);
  col.r = nullptr;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  ms::setLogName("ms-lcm-ping");
  std::string role, sizes = "100,10000,1000000", in_channel = "PING", out_channel;
  int count = 1000;
  double rate = 0, max_rate_probe = 0;
  bool require_lossless = false;
  ms::Cli cli("ms-lcm-ping",
              "LCM transport baseline: `pong` echoes PING on PONG; `ping` measures; `relay` "
              "republishes one channel on another (a chain of hops).");
  cli.omit({"--robot", "--params"});  // not used: not offered
  cli.positional("ROLE", "ping | pong | relay", &role);
  cli.option("--in", "CHANNEL", "channel a pong or relay listens to (default PING)", &in_channel);
  cli.option("--out", "CHANNEL", "channel a relay republishes on (relay; required)", &out_channel);
  cli.option("--sizes", "LIST", "comma-separated payload sizes in bytes (ping)", &sizes);
  cli.option("--count", "N", "pings per size (ping; default 1000)", &count);
  cli.option("--rate", "HZ", "send rate; 0 = one in flight at a time (default)", &rate);
  cli.option("--max-rate", "HZ", "also find the highest lossless rate of 100 B messages, up to HZ",
             &max_rate_probe);
  cli.flag("--require-lossless", "exit 1 if any ping is lost", &require_lossless);
  cli.parse(argc, argv);
  if (role != "ping" && role != "pong" && role != "relay") {
    std::fprintf(stderr, "ms-lcm-ping: ROLE must be ping, pong or relay\n%s", cli.usage().c_str());
    return 2;
  }
  if (role == "relay" && (out_channel.empty() || out_channel == in_channel)) {
    std::fprintf(stderr, "ms-lcm-ping: relay needs --out CHANNEL other than --in (%s)\n%s",
                 in_channel.c_str(), cli.usage().c_str());
    return 2;
  }
  if (in_channel.empty()) {
    std::fprintf(stderr, "ms-lcm-ping: --in must name a channel\n%s", cli.usage().c_str());
    return 2;
  }
  std::vector<int> size_list;
  {
    std::stringstream ss(sizes);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      char* end = nullptr;
      const long v = std::strtol(tok.c_str(), &end, 10);
      if (tok.empty() || *end || v < 0 || v > 64 * 1024 * 1024) {
        std::fprintf(stderr, "ms-lcm-ping: bad size '%s'\n%s", tok.c_str(), cli.usage().c_str());
        return 2;
      }
      size_list.push_back(static_cast<int>(v));
    }
  }
  if (count <= 0) {
    std::fprintf(stderr, "ms-lcm-ping: --count must be positive\n");
    return 2;
  }
  ms::installStopHandlers();

  if (role == "relay") {
    ms::Node node(cli.lcm_url, "ms-lcm-ping-relay");
    if (!node.good()) return 1;
    node.enableStatus(out_channel + ".NODE_STATUS");
    node.subscribe<motionstack::ping_t>(in_channel,
                                        [&](const motionstack::ping_t& m, const std::string&) {
                                          if (node.publish(out_channel, m) != 0) ++g_send_failures;
                                        });
    const int rc = node.run();
    std::fprintf(stderr, "relay %s -> %s: %ld received, %ld send failures\n", in_channel.c_str(),
                 out_channel.c_str(), node.received(), g_send_failures);
    return rc;
  }

  if (role == "pong") {
    ms::Node node(cli.lcm_url, "ms-lcm-ping-pong");
    if (!node.good()) return 1;
    node.enableStatus("PONG.NODE_STATUS");
    node.subscribe<motionstack::ping_t>(in_channel,
                                        [&](const motionstack::ping_t& m, const std::string&) {
                                          motionstack::ping_t r = m;
                                          r.recv_utime = monoUs();
                                          if (node.publish("PONG", r) != 0) ++g_send_failures;
                                        });
    const int rc = node.run();
    std::fprintf(stderr, "pong: %ld received, %ld send failures\n", node.received(),
                 g_send_failures);
    return rc;
  }

  ms::Node node(cli.lcm_url, "ms-lcm-ping");
  if (!node.good()) return 1;
  Collector col;
  node.subscribe<motionstack::ping_t>(
      "PONG", [&](const motionstack::ping_t& m, const std::string&) {
        if (m.seq == -1) col.pong_up = true;
        Result* r = col.r;
        if (!r || m.size != r->size || m.seq < 0 ||
            m.seq >= static_cast<int64_t>(col.seen.size()) || col.seen[m.seq])
          return;
        col.seen[m.seq] = true;
        ++r->received;
        r->hop_us.push_back(static_cast<double>(m.recv_utime - m.send_utime));
        r->rtt_us.push_back(static_cast<double>(monoUs() - m.send_utime));
      });
  // Wait until the pong answers (it may still be starting).
  {
    motionstack::ping_t probe;
    probe.seq = -1;
    probe.size = 0;
    probe.recv_utime = 0;
    for (int i = 0; i < 100 && !col.pong_up && !ms::stopRequested(); ++i) {
      probe.send_utime = monoUs();
      node.publish("PING", probe);
      node.spinOnce(50);
    }
    if (!col.pong_up) {
      std::fprintf(stderr, "ms-lcm-ping: no pong answered within 5 s on %s\n", cli.lcm_url.c_str());
      return 1;
    }
  }
  bool lossless = true;
  std::printf("%10s %8s %8s %8s %10s %10s %10s %10s %10s\n", "size_B", "sent", "recv", "loss_%",
              "hop_p50_us", "hop_p99_us", "hop_max_us", "rtt_p50_us", "rtt_p99_us");
  for (int size : size_list) {
    Result r = runSize(node, col, size, count, rate, 1.0);
    const double loss = 100.0 * (r.sent - r.received) / std::max<long>(1, r.sent);
    if (r.received != r.sent) lossless = false;
    std::printf("%10d %8ld %8ld %8.2f %10.1f %10.1f %10.1f %10.1f %10.1f\n", size, r.sent,
                r.received, loss, pct(r.hop_us, 0.5), pct(r.hop_us, 0.99), pct(r.hop_us, 1.0),
                pct(r.rtt_us, 0.5), pct(r.rtt_us, 0.99));
    std::fflush(stdout);
  }
  if (max_rate_probe > 0) {
    double best = 0;
    for (double hz = 1000; hz <= max_rate_probe && !ms::stopRequested(); hz *= 2) {
      const long c = static_cast<long>(std::max(1000.0, hz * 0.5));
      Result r = runSize(node, col, 100, c, hz, 1.0);
      const bool ok = r.received == r.sent;
      std::printf("rate %8.0f Hz: %ld/%ld received%s\n", hz, r.received, r.sent,
                  ok ? "" : "  (loss)");
      if (!ok) break;
      best = hz;
    }
    std::printf("max lossless rate (100 B): %.0f Hz\n", best);
  }
  if (g_send_failures) std::printf("send failures: %ld\n", g_send_failures);
  return (require_lossless && !lossless) ? 1 : 0;
}
