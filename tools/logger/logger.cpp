// ms-logger: records every LCM message into an LCM log file (lcm-logplayer compatible).
//
// Why not only Debian's lcm-logger: in LCM 1.3.1 it leaves its subscription at the default
// queue capacity of 30 messages, so when its dispatch lags (CPU load, bursts: a lock-step
// run publishes as fast as the stack answers) it silently drops messages. Measured on this
// machine, 20000 messages of 220 B published in 0.36 s (about 55 kHz), both loggers
// recording at once, three runs: lcm-logger kept 9481, 13584 and 9986; ms-logger kept all
// 20000 each time. Here the queue is unlimited and the file is flushed every 100 ms, every
// 32 KiB and on SIGINT/SIGTERM. Same essentials as lcm-logger: FILE, --force, --channel REGEX,
// --lcm-url (default $LCM_DEFAULT_URL). Unlike lcm-logger it listens on every placed port of
// the base URL (lcm_url.h "Channel placement"), or with --robots on the world port and those
// robots' ports only.
//
// Every write and flush is checked: when one fails (a full disk, an I/O error) the file is
// cut back to the last event known to be complete, the logger prints
// "ms-logger: log incomplete: disk full ..." (or the error) and exits with code 3, so a
// runner never takes a torn log for a complete one. Exit 0 only when every received message
// is in the file.
#include <stdio_ext.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "ms/bus.h"
#include "ms/cli.h"
#include "ms/lcm_url.h"
#include "ms/node.h"

namespace {
struct Ctx {
  lcm::LogFile* log;
  long n = 0;  // messages handed to the file
  long bytes = 0;
  long durable_n = 0;       // messages known to be in the file (at the last good flush)
  long durable_off = 0;     // file size at the last good flush
  int error = 0;            // errno of the first failed write / flush (0 = none)
  long received_after = 0;  // messages received after the failure (lost)
};

// Flushes; on success remembers the complete prefix, on failure records errno.
bool flushLog(Ctx* c) {
  if (c->error) return false;
  FILE* f = c->log->getFilePtr();
  if (std::fflush(f) != 0 || std::ferror(f)) {
    c->error = errno ? errno : EIO;
    return false;
  }
  c->durable_n = c->n;
  c->durable_off = std::ftell(f);
  return true;
}

std::string describe(int err) {
  return err == ENOSPC || err == EDQUOT ? std::string("disk full (") + std::strerror(err) + ")"
                                        : std::string("write error (") + std::strerror(err) + ")";
}
}  // namespace

// Sets SO_RCVBUFFORCE on every UDP socket of this process (LCM's receive sockets, opened at
// the first subscription). Returns how many were raised, -1 when the kernel refused
// (no CAP_NET_ADMIN: the URL's recv_buf_size, capped by rmem_max, stays).
static int forceReceiveBuffers(int bytes) {
  int raised = 0;
  for (int fd : ms::Bus::socketFds()) {
    int type = 0;
    socklen_t len = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) continue;
    if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0) return -1;
    ++raised;
  }
  return raised;
}

int main(int argc, char** argv) {
  std::string file, channel = ".*";
  bool force = false;
  ms::Cli cli("ms-logger",
              "Records every LCM message to FILE (an LCM log, readable by lcm-logplayer,\n"
              "ms-report and ms-replay). Stops and flushes on SIGINT/SIGTERM.");
  cli.omit({"--robot", "--params"});  // not used: not offered
  cli.positional("FILE", "log file to write", &file);
  cli.flag("-f,--force", "overwrite FILE if it exists (as lcm-logger -f)", &force);
  cli.option("--channel", "REGEX", "channels to record (default .*)", &channel);
  std::string robots_csv;
  cli.option("--robots", "R1,R2,...",
             "record the world channels and these robots' only (1 + 2 per robot ports "
             "instead of every port of the base URL; ms-scenario passes its robots)",
             &robots_csv);
  cli.parse(argc, argv);
  std::vector<std::string> robots;
  for (std::size_t a = 0, b; !robots_csv.empty() && a <= robots_csv.size(); a = b + 1) {
    b = robots_csv.find(',', a);
    if (b == std::string::npos) b = robots_csv.size();
    const std::string r = robots_csv.substr(a, b - a);
    if (r.empty() || r.find_first_of(". \t") != std::string::npos) {
      std::fprintf(stderr, "ms-logger: --robots: '%s' is not a robot name (R1,R2,...)\n",
                   r.c_str());
      return 2;
    }
    robots.push_back(r);
  }
  ms::installStopHandlers();
  if (!force && std::filesystem::exists(file)) {
    std::fprintf(stderr, "ms-logger: refusing to overwrite %s (use --force)\n", file.c_str());
    return 1;
  }
  lcm::LogFile log(file, "w");
  if (!log.good()) {
    std::fprintf(stderr, "ms-logger: cannot write %s\n", file.c_str());
    return 1;
  }
  const std::string url = ms::withRecvBuf(cli.lcm_url);
  ms::checkTransport(url, "ms-logger");
  // Every placed port of the base URL (world, each robot slot, each heavy slot): the whole
  // run in one log. Unlimited queues: never drop.
  ms::Bus lcm(url);
  lcm.setDefaultQueueCapacity(0);
  lcm.setPatternRobots(robots);
  if (!lcm.good()) {
    std::fprintf(stderr, "ms-logger: cannot open LCM on %s\n", url.c_str());
    return 1;
  }
  Ctx ctx{&log};
  auto* sub = lcm.subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rb, const std::string& ch, Ctx* c) {
        if (c->error) {
          ++c->received_after;
          return;
        }
        lcm::LogEvent ev;
        ev.eventnum = c->n;
        ev.timestamp = rb->recv_utime;
        ev.channel = ch;
        ev.datalen = static_cast<int32_t>(rb->data_size);
        ev.data = rb->data;
        if (c->log->writeEvent(&ev) != 0 || std::ferror(c->log->getFilePtr())) {
          c->error = errno ? errno : EIO;
          ++c->received_after;
          return;
        }
        ++c->n;
        c->bytes += rb->data_size;
      },
      &ctx);
  sub->setQueueCapacity(0);  // unlimited: never drop
  // A lock-step sim no longer waits for anyone but the stack: 1.5 MB of camera per tick at
  // hundreds of ticks a second overran the 4 MiB receive buffer (net.core.rmem_max here)
  // whenever the logger was descheduled, and a cart log kept 236 of 301 IMAGEs. Root (or
  // CAP_NET_ADMIN) may exceed rmem_max: every receive socket of this process gets 64 MiB.
  const int forced = forceReceiveBuffers(64 << 20);
  if (forced < 0)
    std::fprintf(stderr,
                 "ms-logger: warning: cannot raise the UDP receive buffers beyond "
                 "net.core.rmem_max (not root): large messages may be lost under load\n");
  const std::size_t nports = !ms::placementEnabled(url) || !ms::isChannelPattern(channel) ? 1
                             : robots.empty() ? ms::allOffsets(url).size()
                                              : ms::robotOffsets(robots).size();
  std::fprintf(stderr, "ms-logger: recording %s on %s (%zu port%s%s%s) to %s\n", channel.c_str(),
               url.c_str(), nports, nports > 1 ? "s" : "", robots.empty() ? "" : ": world + ",
               robots_csv.c_str(), file.c_str());
  auto next_flush = std::chrono::steady_clock::now();
  long flushed_bytes = 0;
  int lcm_error = 0;
  while (!ms::stopRequested() && !ctx.error) {
    if (lcm.handleTimeout(50) < 0 && !ms::stopRequested()) {
      lcm_error = 1;
      break;
    }
    // Every 100 ms, and every 32 KiB written: what a failure (a full disk) keeps is then a
    // recent prefix, also when the first 100 ms of a burst would fill the disk.
    if (std::chrono::steady_clock::now() >= next_flush || ctx.bytes - flushed_bytes >= 32768) {
      flushLog(&ctx);
      flushed_bytes = ctx.bytes;
      next_flush = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    }
  }
  // Drain: LCM's receive thread may still be pulling a backlog from the socket (the stop
  // request can come while the logger lags under load), so wait until the bus has been
  // quiet for 200 ms, not just until LCM's queue is momentarily empty.
  if (!ctx.error)
    while (lcm.handleTimeout(200) > 0 && !ctx.error) {
    }
  flushLog(&ctx);
  if (ctx.error) {
    // Cut the torn tail so that the file is a clean prefix of whole events.
    __fpurge(log.getFilePtr());  // drop what could not be written: fclose must not retry it
    const bool cut = ftruncate(fileno(log.getFilePtr()), ctx.durable_off) == 0;
    std::fprintf(stderr,
                 "ms-logger: log incomplete: %s: %s holds the first %ld messages (%s); "
                 "%ld later messages lost\n",
                 describe(ctx.error).c_str(), file.c_str(), ctx.durable_n,
                 cut ? "cut back to the last complete event" : "its tail may be torn",
                 ctx.n - ctx.durable_n + ctx.received_after);
    return 3;
  }
  if (lcm_error) {
    std::fprintf(stderr, "ms-logger: log incomplete: LCM receive failed after %ld messages\n",
                 ctx.n);
    return 3;
  }
  std::fprintf(stderr, "ms-logger: %ld messages, %ld bytes\n", ctx.n, ctx.bytes);
  return 0;
}
