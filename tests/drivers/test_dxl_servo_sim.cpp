// The emulated X-series servo bus (the core of ms-dxl-emulator).
#include <gtest/gtest.h>

#include <cmath>

#include "ms/dynamixel/control_table.h"
#include "ms/dynamixel/servo_sim.h"

using namespace ms::dxl;

namespace {
std::vector<Packet> run(ServoBusSim& bus, const std::vector<uint8_t>& wire) {
  Parser in;
  in.feed(wire);
  Packet inst;
  EXPECT_TRUE(in.next(&inst));
  Parser out;
  for (const auto& r : bus.handle(inst)) out.feed(r);
  std::vector<Packet> got;
  Packet p;
  while (out.next(&p)) got.push_back(p);
  return got;
}
std::vector<uint8_t> u32(int32_t v) {
  std::vector<uint8_t> d;
  putU32(&d, static_cast<uint32_t>(v));
  return d;
}
}  // namespace

TEST(DxlServoSim, PingReadWriteAndRules) {
  ServoBusSim bus({1, 2}, ServoConfig{});
  auto r = run(bus, ping(2));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(getU16(r[0].data().data()), 1030);
  EXPECT_TRUE(run(bus, ping(3)).empty());
  EXPECT_EQ(run(bus, ping(kBroadcastId)).size(), 2u);
  // Velocity mode needs torque off (EEPROM); then torque on; EEPROM now refused.
  r = run(bus, write(1, addr::kOperatingMode, {kVelocityMode}));
  EXPECT_EQ(r.at(0).error(), 0);
  r = run(bus, write(1, addr::kTorqueEnable, {1}));
  EXPECT_EQ(r.at(0).error(), 0);
  r = run(bus, write(1, addr::kOperatingMode, {3}));
  EXPECT_EQ(r.at(0).error(), kErrAccess);
  // Above the velocity limit: data limit error, goal unchanged.
  r = run(bus, write(1, addr::kGoalVelocity, u32(231)));
  EXPECT_EQ(r.at(0).error(), kErrDataLimit);
  r = run(bus, write(1, addr::kGoalVelocity, u32(-100)));
  EXPECT_EQ(r.at(0).error(), 0);
  EXPECT_EQ(bus.servo(1)->goalVelocity(), -100);
  r = run(bus, read(1, addr::kGoalVelocity, 4));
  EXPECT_EQ(getS32(r.at(0).data().data()), -100);
}

TEST(DxlServoSim, MotorIsFirstOrderAndIntegratesPosition) {
  ServoBusSim bus({1}, ServoConfig{});
  run(bus, write(1, addr::kOperatingMode, {kVelocityMode}));
  run(bus, write(1, addr::kTorqueEnable, {1}));
  run(bus, syncWrite(addr::kGoalVelocity, 4, {1}, {u32(200)}));
  const double target = 200 * kVelocityUnitRadS;
  for (int i = 0; i < 30; ++i) bus.step(0.001);  // one time constant
  EXPECT_NEAR(bus.servo(1)->velocity(), target * (1 - std::exp(-1.0)), 0.01 * target);
  for (int i = 0; i < 970; ++i) bus.step(0.001);
  EXPECT_NEAR(bus.servo(1)->velocity(), target, 1e-6 * target);
  // Sync Read of velocity + position (128, 8 bytes).
  auto r = run(bus, syncRead(addr::kPresentVelocity, 8, {1}));
  ASSERT_EQ(r.size(), 1u);
  const auto d = r[0].data();
  EXPECT_EQ(getS32(&d[0]), 200);
  const double pos = getS32(&d[4]) * kRadPerPositionUnit;
  EXPECT_NEAR(pos, bus.servo(1)->position(), kRadPerPositionUnit);
  EXPECT_NEAR(pos, target * (1.0 - 0.03), 0.02);  // lag of one time constant
  // Profile Acceleration limits the rate of change.
  run(bus, write(1, addr::kProfileAcceleration, u32(10)));
  run(bus, syncWrite(addr::kGoalVelocity, 4, {1}, {u32(-200)}));
  bus.step(0.1);
  EXPECT_NEAR(bus.servo(1)->velocity(), target - 10 * kProfileAccelUnitRadS2 * 0.1, 1e-9);
  EXPECT_EQ(bus.syncReads(), 1);
  EXPECT_EQ(bus.syncWrites(), 2);
}

// The emulator's cycle count is the driver's period count: a retry Sync Read of the servos
// that did not answer (the driver's second read in a period) is not a new cycle. Counting it
// made DxlProcess.LostActuation... see 4 cycles for 3 periods when replies were late.
TEST(DxlServoSim, RetryOfMissingServosIsNotANewCycle) {
  ServoBusSim bus({1, 2, 3}, ServoConfig{});
  run(bus, syncRead(addr::kPresentVelocity, 8, {1, 2, 3}));
  EXPECT_EQ(bus.syncReads(), 1);
  EXPECT_EQ(run(bus, syncRead(addr::kPresentVelocity, 8, {2})).size(), 1u) << "answered";
  EXPECT_EQ(bus.syncReads(), 1);
  run(bus, syncRead(addr::kPresentVelocity, 8, {1, 2, 3}));
  EXPECT_EQ(bus.syncReads(), 2);
}

TEST(DxlServoSim, HardwareErrorSetsTheAlertBitUntilReboot) {
  ServoBusSim bus({1, 2}, ServoConfig{});
  run(bus, write(1, addr::kOperatingMode, {kVelocityMode}));
  run(bus, write(1, addr::kTorqueEnable, {1}));
  bus.servo(1)->setHardwareError(kHwOverload);
  EXPECT_FALSE(bus.servo(1)->torque());
  auto r = run(bus, syncRead(addr::kPresentVelocity, 8, {1, 2}));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].error() & kAlertBit, kAlertBit);
  EXPECT_EQ(r[1].error(), 0);
  r = run(bus, read(1, addr::kHardwareErrorStatus, 1));
  EXPECT_EQ(r.at(0).data().at(0), kHwOverload);
  EXPECT_NE(run(bus, write(1, addr::kTorqueEnable, {1})).at(0).error() & 0x7F, 0);
  run(bus, reboot(1));
  EXPECT_EQ(bus.servo(1)->hardwareError(), 0);
  EXPECT_EQ(bus.servo(1)->reg8(addr::kOperatingMode), kVelocityMode);  // EEPROM kept
  // A dead servo answers nothing.
  bus.setDead(2, true);
  EXPECT_EQ(run(bus, syncRead(addr::kPresentVelocity, 8, {1, 2})).size(), 1u);
}
