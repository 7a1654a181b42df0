// ms-logger records every message exactly once, in order, and refuses to overwrite.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "harness.h"
#include "motionstack/ping_t.hpp"
#include "ms/lcm_url.h"

using namespace ms::test;

TEST(Logger, RecordsABurstCompletelyAndInOrder) {
  const std::string dir = tempDir("logger");
  ProcessGroup pg(ms::isolatedUrl());
  const std::string log = dir + "/rec.lcm";
  const pid_t p = pg.spawn(bin("ms-logger"), {log}, dir + "/logger.out");
  lcm::LCM l(pg.url());
  motionstack::ping_t m{};
  m.size = 100;
  m.payload.resize(100);
  // Warm up until the logger writes, then a burst without pauses.
  for (int i = 0;
       i < 200 && (!std::filesystem::exists(log) || std::filesystem::file_size(log) == 0); ++i) {
    m.seq = -1;
    l.publish("WARMUP", &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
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
