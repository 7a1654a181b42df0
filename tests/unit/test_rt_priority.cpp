// Issue 15: a controller launched with `rt_priority: N, rt_when: active` (ms-launch passes
// MS_RT_PRIORITY_WHEN_ACTIVE=N) runs its main thread under SCHED_FIFO N while it publishes
// commands that are not IDLE, and with normal scheduling while idle, so the idle
// controllers of a stack do not compete with the active one.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>

#include "motionstack/controller_cmd_t.hpp"
#include "motionstack/robot_state_t.hpp"
#include "ms/lcm_url.h"
#include "ms/module.h"

namespace {
int policy() {
  return sched_getscheduler(0) & ~SCHED_RESET_ON_FORK;
}
int priority() {
  sched_param sp{};
  sched_getparam(0, &sp);
  return sp.sched_priority;
}
}  // namespace

TEST(RtPriority, ControllerIsRealTimeOnlyWhileItCommands) {
  if (geteuid() != 0) GTEST_SKIP() << "SCHED_FIFO needs root (CAP_SYS_NICE)";
  ASSERT_EQ(policy(), SCHED_OTHER);
  setenv("MS_RT_PRIORITY_WHEN_ACTIVE", "6", 1);
  const std::string url = ms::isolatedUrl();
  const char* argv[] = {"ms-test-rt", "--lcm-url", url.c_str(), "--robot", "r1"};
  ms::Module m("ms-test-rt", "test", "r1");
  m.parse(5, const_cast<char**>(argv));
  m.input<motionstack::robot_state_t>("STATE");
  ASSERT_TRUE(m.open());
  unsetenv("MS_RT_PRIORITY_WHEN_ACTIVE");
  EXPECT_EQ(m.rtPriorityWhenActive(), 6);
  auto cmd = m.command(1000, "TEST");
  m.publish("CMD_TEST", cmd);  // IDLE
  EXPECT_EQ(policy(), SCHED_OTHER);
  EXPECT_FALSE(m.realtimeNow());
  cmd.status = motionstack::controller_cmd_t::ACTIVE;
  m.publish("CMD_TEST", cmd);
  EXPECT_EQ(policy(), SCHED_FIFO);
  EXPECT_EQ(priority(), 6);
  EXPECT_TRUE(m.realtimeNow());
  cmd.status = motionstack::controller_cmd_t::IDLE;
  m.publish("CMD_TEST", cmd);
  EXPECT_EQ(policy(), SCHED_OTHER);
  EXPECT_FALSE(m.realtimeNow());
}

TEST(RtPriority, WithoutTheVariableNothingChanges) {
  unsetenv("MS_RT_PRIORITY_WHEN_ACTIVE");
  const std::string url = ms::isolatedUrl();
  const char* argv[] = {"ms-test-rt", "--lcm-url", url.c_str(), "--robot", "r1"};
  ms::Module m("ms-test-rt", "test", "r1");
  m.parse(5, const_cast<char**>(argv));
  m.input<motionstack::robot_state_t>("STATE");
  ASSERT_TRUE(m.open());
  const int before = policy();
  auto cmd = m.command(1000, "TEST");
  cmd.status = motionstack::controller_cmd_t::ACTIVE;
  m.publish("CMD_TEST", cmd);
  EXPECT_EQ(policy(), before);
  EXPECT_EQ(m.rtPriorityWhenActive(), 0);
}
