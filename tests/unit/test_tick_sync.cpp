#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ms/tick_sync.h"

using ms::TickSync;

namespace {
struct Fired {
  int64_t utime;
  int a, b;
  int64_t slow_utime;
};
}  // namespace

TEST(TickSync, ExactFiresOncePerCompleteTickAnyOrder) {
  std::vector<Fired> fired;
  TickSync sync(TickSync::Mode::Exact, {"a", "b"}, {}, [&](int64_t u, const TickSync::Inputs& in) {
    fired.push_back({u, *in.get<int>("a"), *in.get<int>("b"), -1});
  });
  sync.push("b", 100, 2);
  EXPECT_TRUE(fired.empty());
  sync.push("a", 100, 1);
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].utime, 100);
  EXPECT_EQ(fired[0].a, 1);
  EXPECT_EQ(fired[0].b, 2);
  sync.push("a", 100, 9);  // late duplicate for a fired tick
  EXPECT_EQ(sync.late(), 1);
  EXPECT_EQ(fired.size(), 1u);
}

TEST(TickSync, ExactDropsIncompleteOlderTicks) {
  std::vector<int64_t> fired;
  TickSync sync(TickSync::Mode::Exact, {"a", "b"}, {},
                [&](int64_t u, const TickSync::Inputs&) { fired.push_back(u); });
  sync.push("a", 100, 1);  // b for 100 never comes
  sync.push("a", 200, 1);
  sync.push("b", 200, 1);
  ASSERT_EQ(fired, std::vector<int64_t>({200}));
  EXPECT_EQ(sync.dropped(), 1);
  EXPECT_EQ(sync.pending(), 0u);
  sync.push("b", 100, 1);  // too late now
  EXPECT_EQ(sync.late(), 1);
}

// Arrival order of inputs (including the slow optional one) does not change what fires.
TEST(TickSync, ExactIsDeterministicUnderShuffledArrival) {
  struct Msg {
    std::string name;
    int64_t utime;
    int value;
  };
  std::vector<Msg> msgs;
  for (int t = 1; t <= 20; ++t) {
    msgs.push_back({"a", t * 10, t});
    msgs.push_back({"b", t * 10, 100 + t});
    if (t % 3 == 0) msgs.push_back({"slow", t * 10, 1000 + t});
  }
  auto run = [&](std::vector<Msg> order) {
    std::vector<Fired> out;
    TickSync sync(TickSync::Mode::Exact, {"a", "b"}, {"slow"},
                  [&](int64_t u, const TickSync::Inputs& in) {
                    out.push_back({u, *in.get<int>("a"), *in.get<int>("b"), in.utimeOf("slow")});
                  });
    for (const auto& m : order) sync.push(m.name, m.utime, m.value);
    return out;
  };
  // Shuffle only within each tick (messages of one tick arrive in any order; ticks in order).
  std::mt19937 rng(42);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Msg> order;
    for (int t = 1; t <= 20; ++t) {
      std::vector<Msg> tick;
      for (const auto& m : msgs)
        if (m.utime == t * 10) tick.push_back(m);
      std::shuffle(tick.begin(), tick.end(), rng);
      order.insert(order.end(), tick.begin(), tick.end());
    }
    const auto out = run(order);
    ASSERT_EQ(out.size(), 20u);
    for (int t = 1; t <= 20; ++t) {
      EXPECT_EQ(out[t - 1].utime, t * 10);
      // The slow input comes from a strictly earlier tick: the last multiple of 3 below t.
      const int last = ((t - 1) / 3) * 3;
      EXPECT_EQ(out[t - 1].slow_utime, last > 0 ? last * 10 : -1) << "tick " << t;
    }
  }
}

TEST(TickSync, LatestFiresOnTrigger) {
  std::vector<std::pair<int64_t, int>> fired;
  TickSync sync(
      TickSync::Mode::Latest, {"state", "ball"}, {},
      [&](int64_t u, const TickSync::Inputs& in) {
        fired.push_back({u, *in.get<int>("ball")});
      },
      "state");
  sync.push("state", 10, 0);  // ball never seen: no fire
  EXPECT_TRUE(fired.empty());
  EXPECT_EQ(sync.dropped(), 1);
  sync.push("ball", 5, 7);
  EXPECT_TRUE(fired.empty());  // not the trigger
  sync.push("state", 20, 0);
  sync.push("ball", 25, 8);
  sync.push("state", 30, 0);
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[0].first, 20);
  EXPECT_EQ(fired[0].second, 7);
  EXPECT_EQ(fired[1].first, 30);
  EXPECT_EQ(fired[1].second, 8);
}

TEST(TickSync, UnknownInputsCountedAndPendingBounded) {
  int fired = 0;
  TickSync sync(TickSync::Mode::Exact, {"a", "b"}, {},
                [&](int64_t, const TickSync::Inputs&) { ++fired; });
  sync.push("zzz", 1, 0);
  EXPECT_EQ(sync.unknown(), 1);
  for (int i = 0; i < 1000; ++i) sync.push("a", i + 1, 0);
  EXPECT_LE(sync.pending(), TickSync::kMaxPending);
  EXPECT_EQ(fired, 0);
}
