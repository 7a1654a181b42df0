// ms-logger records every message exactly once, in order, and refuses to overwrite.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "harness.h"
#include "motionstack/ping_t.hpp"
#include "ms/bus.h"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {
// Publishes small messages on `channel` until the logger has written something to `log`.
void warmUp(ms::Bus& l, const std::string& log, const std::string& channel = "WARMUP") {
  motionstack::ping_t m{};
  m.seq = -1;
  m.size = 100;
  m.payload.resize(100);
  for (int i = 0;
       i < 200 && (!std::filesystem::exists(log) || std::filesystem::file_size(log) == 0); ++i) {
    l.publish(channel, &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// An ms-logger recording DIR/rec.lcm on a private URL (with `args` after the file), and a
// bus to feed it.
struct LoggerRun {
  std::string dir;
  ProcessGroup pg{ms::isolatedUrl()};
  std::string log = dir + "/rec.lcm";
  pid_t pid;
  ms::Bus bus{pg.url()};
  explicit LoggerRun(const std::string& tag, std::vector<std::string> args = {})
      : dir(tempDir(tag)), pid(start(std::move(args))) {}
  std::string said() const { return readFile(dir + "/logger.out"); }

 private:
  pid_t start(std::vector<std::string> args) {
    args.insert(args.begin(), log);
    return pg.spawn(bin("ms-logger"), args, dir + "/logger.out");
  }
};
}  // namespace

TEST(Logger, RecordsABurstCompletelyAndInOrder) {
  LoggerRun run("logger");
  auto& [dir, pg, log, p, l] = run;
  motionstack::ping_t m{};
  m.size = 100;
  m.payload.resize(100);
  // Warm up until the logger writes, then a burst without pauses.
  warmUp(l, log);
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    m.seq = i;
    l.publish("BURST", &m);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(pg.stop(p), 0);
  lcm::LogFile f(log, "r");
  ASSERT_TRUE(f.good());
  int64_t expect = 0;
  int got = 0;
  while (const lcm::LogEvent* ev = f.readNextEvent()) {
    if (ev->channel != "BURST") continue;
    motionstack::ping_t r;
    ASSERT_GE(r.decode(ev->data, 0, ev->datalen), 0);
    EXPECT_EQ(r.seq, expect++);
    ++got;
  }
  EXPECT_EQ(got, n) << readFile(dir + "/logger.out");
  // Without --force an existing file is kept.
  const pid_t q = pg.spawn(bin("ms-logger"), {log}, dir + "/again.out");
  auto code = pg.wait(q, 10);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1);
  EXPECT_NE(readFile(dir + "/again.out").find("refusing to overwrite"), std::string::npos);
}

namespace {
// Publishes pings on the logger's bus until it exits (or timeout_s); returns its exit code.
std::optional<int> feedUntilExit(ProcessGroup& pg, pid_t p, double timeout_s, int payload) {
  ms::Bus l(pg.url());
  motionstack::ping_t m{};
  m.size = payload;
  m.payload.resize(payload);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (int i = 0; std::chrono::steady_clock::now() < end; ++i) {
    m.seq = i;
    l.publish("FILL", &m);
    if (i % 50 == 0) {
      if (auto c = pg.wait(p, 0.01)) return c;
    }
  }
  return pg.wait(p, 1);
}
}  // namespace

// Issue 11.3, injected at the device: every write fails with ENOSPC (/dev/full). The old
// logger counted the messages and exited 0.
// A stalled logger (SIGSTOP: descheduled under load) while 20 messages of 1 MB arrive, as
// a fast lock-step cart run sends its camera: with only the URL's 4 MiB receive buffer
// (net.core.rmem_max) most were lost; ms-logger raises its sockets to 64 MiB (root) and
// records them all once it runs again.
TEST(Logger, StalledLoggerKeepsABurstOfMegabyteMessages) {
  if (geteuid() != 0) GTEST_SKIP() << "SO_RCVBUFFORCE needs root (CAP_NET_ADMIN)";
  LoggerRun run("logger_mb");
  auto& [dir, pg, log, p, l] = run;
  warmUp(l, log);
  motionstack::ping_t m{};
  m.size = 100;
  m.payload.resize(100);
  ASSERT_EQ(kill(p, SIGSTOP), 0);
  const int n = 20;
  m.size = 1 << 20;
  m.payload.assign(m.size, 7);
  for (int i = 0; i < n; ++i) {
    m.seq = i;
    l.publish("BIG", &m);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(kill(p, SIGCONT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_EQ(pg.stop(p), 0);
  lcm::LogFile f(log, "r");
  ASSERT_TRUE(f.good());
  int got = 0;
  while (const lcm::LogEvent* ev = f.readNextEvent())
    if (ev->channel == "BIG" && ev->datalen > (1 << 20)) ++got;
  EXPECT_EQ(got, n) << readFile(dir + "/logger.out");
}

TEST(Logger, WriteFailureSaysLogIncompleteAndExitsThree) {
  const std::string dir = tempDir("logger_full");
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t p = pg.spawn(bin("ms-logger"), {"--force", "/dev/full"}, dir + "/logger.out");
  auto code = feedUntilExit(pg, p, 10, 200);
  ASSERT_TRUE(code) << "ms-logger kept running on a failing device";
  EXPECT_EQ(*code, 3) << readFile(dir + "/logger.out");
  EXPECT_NE(readFile(dir + "/logger.out").find("log incomplete: disk full"), std::string::npos)
      << readFile(dir + "/logger.out");
}

// Issue 11.3 on a real small filesystem: exit 3, and the file is a clean prefix of whole
// events (the old logger left a torn tail and exited 0).
TEST(Logger, FullFilesystemLeavesACleanPrefixAndExitsThree) {
  const std::string dir = tempDir("logger_tmpfs");
  const std::string mnt = dir + "/mnt";
  std::filesystem::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a 64 KiB tmpfs (" << std::strerror(errno)
                 << "): full-filesystem test skipped (needs root / CAP_SYS_ADMIN)";
  struct Unmount {
    std::string m;
    ~Unmount() { umount2(m.c_str(), MNT_DETACH); }
  } um{mnt};
  ProcessGroup pg(ms::isolatedUrl());
  const std::string log = mnt + "/rec.lcm";
  const pid_t p = pg.spawn(bin("ms-logger"), {log}, dir + "/logger.out");
  auto code = feedUntilExit(pg, p, 20, 300);
  const std::string said = readFile(dir + "/logger.out");
  ASSERT_TRUE(code) << "ms-logger did not notice the full filesystem\n" << said;
  EXPECT_EQ(*code, 3) << said;
  EXPECT_NE(said.find("log incomplete: disk full"), std::string::npos) << said;
  // "holds the first N messages": the file has exactly N whole, decodable events.
  const auto at = said.find("holds the first ");
  ASSERT_NE(at, std::string::npos) << said;
  const long claimed = std::stol(said.substr(at + 16));
  lcm::LogFile f(log, "r");
  ASSERT_TRUE(f.good());
  long got = 0;
  while (const lcm::LogEvent* ev = f.readNextEvent()) {
    if (ev->channel == "FILL") {
      motionstack::ping_t r;
      ASSERT_GE(r.decode(ev->data, 0, ev->datalen), 0);
    }
    ++got;
  }
  EXPECT_GT(got, 0);
  EXPECT_EQ(got, claimed);
}

// Issue 15.2: ms-logger reads its own sockets in batches. One thread publishing on two
// ports (the world lane and a robot lane) in turn: every message is in the log, in the
// order it was published (the batch is written in kernel receive-time order across ports),
// with non-decreasing timestamps. Without batching (--batch-ms 0: LCM's own path, one LCM
// instance per port) every message is there too, but not in time order across ports: the
// order check fails there (it did on the first run of this test).
TEST(Logger, BatchedRecordingKeepsThePublishOrderAcrossPorts) {
  for (const char* batch : {"5", "0"}) {
    SCOPED_TRACE(std::string("--batch-ms ") + batch);
    LoggerRun run("logger_order", {"--batch-ms", batch});
    auto& [dir, pg, log, p, l] = run;
    ASSERT_NE(ms::channelOffset("LOG_WORLD"), ms::channelOffset("r1.LOG_ROBOT"));
    warmUp(l, log);
    motionstack::ping_t m{};
    m.size = 100;
    m.payload.resize(100);
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      m.seq = i;
      l.publish(i % 2 ? "r1.LOG_ROBOT" : "LOG_WORLD", &m);
      if (i % 200 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(pg.stop(p), 0);
    lcm::LogFile f(log, "r");
    ASSERT_TRUE(f.good());
    int64_t expect = 0, last_ts = 0;
    int got = 0, out_of_order = 0;
    while (const lcm::LogEvent* ev = f.readNextEvent()) {
      if (ev->channel != "LOG_WORLD" && ev->channel != "r1.LOG_ROBOT") continue;
      motionstack::ping_t r;
      ASSERT_GE(r.decode(ev->data, 0, ev->datalen), 0);
      if (r.seq != expect || ev->timestamp < last_ts) ++out_of_order;
      expect = r.seq + 1;
      last_ts = ev->timestamp;
      ++got;
    }
    EXPECT_EQ(got, n) << readFile(dir + "/logger.out");
    if (std::string(batch) != "0") {
      EXPECT_EQ(out_of_order, 0);
    }
  }
}

// The timestamps are when a message arrived, not when a batch was read: with the logger
// stopped (SIGSTOP) while two messages are published 150 ms apart and for 150 ms after, each
// is logged at the time it was sent (within 50 ms of the clock read just before sending),
// not at the time the logger read it (at least 150 ms later).
TEST(Logger, TimestampsAreReceiveTimesNotReadTimes) {
  LoggerRun run("logger_ts");
  auto& [dir, pg, log, p, l] = run;
  warmUp(l, log);
  motionstack::ping_t m{};
  m.size = 10;
  m.payload.resize(10);
  auto nowUs = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  ASSERT_EQ(kill(p, SIGSTOP), 0);
  m.seq = 1;
  const int64_t sent_a = nowUs();
  l.publish("TS_A", &m);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  m.seq = 2;
  const int64_t sent_b = nowUs();
  l.publish("r1.TS_B", &m);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_EQ(kill(p, SIGCONT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(pg.stop(p), 0);
  lcm::LogFile f(log, "r");
  ASSERT_TRUE(f.good());
  int64_t ta = -1, tb = -1;
  while (const lcm::LogEvent* ev = f.readNextEvent()) {
    if (ev->channel == "TS_A") ta = ev->timestamp;
    if (ev->channel == "r1.TS_B") tb = ev->timestamp;
  }
  ASSERT_GE(ta, 0) << run.said();
  ASSERT_GE(tb, 0) << run.said();
  EXPECT_GE(ta, sent_a);
  EXPECT_LT(ta - sent_a, 50000);
  EXPECT_GE(tb, sent_b);
  EXPECT_LT(tb - sent_b, 50000);
}

// --channel REGEX in the batched path: only matching channels (LCM's full match).
TEST(Logger, ChannelRegexSelectsChannelsAndBadOptionsAreUsageErrors) {
  LoggerRun run("logger_re", {"--channel", "r1\\..*"});
  auto& [dir, pg, log, p, l] = run;
  warmUp(l, log, "r1.WARM");
  motionstack::ping_t m{};
  m.size = 10;
  m.payload.resize(10);
  for (int i = 0; i < 50; ++i) {
    l.publish("r1.KEEP", &m);
    l.publish("OTHER", &m);
    l.publish("r2.KEEP", &m);
    l.publish("xr1.KEEP", &m);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(pg.stop(p), 0);
  lcm::LogFile f(log, "r");
  ASSERT_TRUE(f.good());
  std::map<std::string, int> seen;
  while (const lcm::LogEvent* ev = f.readNextEvent()) ++seen[ev->channel];
  EXPECT_EQ(seen["r1.KEEP"], 50);
  EXPECT_EQ(seen.count("OTHER") + seen.count("r2.KEEP") + seen.count("xr1.KEEP"), 0u);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{dir + "/a.lcm", "--batch-ms", "-1"},
        std::vector<std::string>{dir + "/b.lcm", "--channel", "("}}) {
    const pid_t q = pg.spawn(bin("ms-logger"), args, dir + "/bad.out");
    auto code = pg.wait(q, 10);
    ASSERT_TRUE(code);
    EXPECT_EQ(*code, 2) << readFile(dir + "/bad.out");
    EXPECT_FALSE(std::filesystem::exists(args[0]));
  }
}
