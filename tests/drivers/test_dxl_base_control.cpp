// ms-dxl-base's command gate (watchdog, e-stop latch, faults, saturation, pan limits),
// Goal Velocity units and encoder odometry across the 32-bit counter wrap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ms/dynamixel/base_config.h"
#include "ms/dynamixel/base_control.h"
#include "ms/dynamixel/control_table.h"
#include "ms/params.h"

using namespace ms::dxl;

TEST(DxlBaseControl, WatchdogEstopAndFaultForceZero) {
  const BaseConfig cfg = BaseConfig::defaults(BaseModel::Omni3);
  CommandGate g(cfg);
  EXPECT_EQ(g.output(0).twist.vx, 0.0) << "nothing received yet";
  g.onActuation({{0.2, 0.1, 0.3}, 0}, false, 10);
  for (long p = 10; p < 13; ++p) EXPECT_EQ(g.output(p).twist.vx, 0.2) << p;
  EXPECT_EQ(g.output(13).twist.vx, 0.0) << "3 periods without ACTUATION";
  EXPECT_NE(g.stopReason(13).find("no ACTUATION"), std::string::npos);
  g.onActuation({{0.2, 0, 0}, 0}, true, 14);
  EXPECT_EQ(g.output(14).twist.vx, 0.0);
  g.onActuation({{0.2, 0, 0}, 0}, false, 15);
  EXPECT_EQ(g.output(15).twist.vx, 0.0) << "estop stays latched";
  g.reset();
  EXPECT_EQ(g.output(15).twist.vx, 0.2);
  g.setFault("id 2 (back): hardware error: overload");
  EXPECT_EQ(g.output(15).twist.vx, 0.0);
  EXPECT_EQ(g.stopReason(15), "id 2 (back): hardware error: overload");
  g.clearFault();
  EXPECT_EQ(g.output(15).twist.vx, 0.2);
}

TEST(DxlBaseControl, GoalUnitsAreClampedSaturatedAndSigned) {
  BaseConfig cfg = BaseConfig::defaults(BaseModel::DiffDrive);
  cfg.directions = {1, -1};
  cfg.geometry.wheel_speed_max = 200 * kVelocityUnitRadS;
  CommandGate g(cfg);
  g.onActuation({{100.0, 0, 0}, 0}, false, 0);  // absurd: clamped into the limits
  const auto u = goalUnits(cfg, g.output(0), {200, 200});
  EXPECT_LE(std::abs(u[0]), 200);
  EXPECT_EQ(u[0], -u[1]) << "mirrored right servo";
  EXPECT_GT(u[0], 0);
  EXPECT_GT(g.saturated(), 0);
  // Registers' Velocity Limit is the last word.
  const auto v = goalUnits(cfg, BodyCommand{{0.5, 0, 0}, 0}, {10, 10});
  EXPECT_EQ(v[0], 10);
  // NaN from nowhere never reaches the bus.
  g.onActuation({{NAN, 0, 0}, 0}, false, 1);
  EXPECT_EQ(goalUnits(cfg, g.output(1), {200, 200}), (std::vector<int32_t>{0, 0}));
}

TEST(DxlBaseControl, PanRateStopsAtTheJointLimits) {
  const BaseConfig cfg = BaseConfig::defaults(BaseModel::CartPan);
  CommandGate g(cfg);
  g.onActuation({{0, 0, 0}, 5.0}, false, 0);
  EXPECT_EQ(g.output(0, 0.0).pan_rate, 1.5);
  EXPECT_EQ(g.output(0, 2.7).pan_rate, 0.0);
  g.onActuation({{0, 0, 0}, -1.0}, false, 0);
  EXPECT_EQ(g.output(0, 2.7).pan_rate, -1.0) << "moving back inside is allowed";
  EXPECT_EQ(g.output(0, -2.7).pan_rate, 0.0);
}

TEST(DxlBaseControl, OdometryAcrossTheCounterWrap) {
  BaseConfig cfg = BaseConfig::defaults(BaseModel::DiffDrive);
  cfg.directions = {1, -1};
  Odometry o(cfg);
  const int32_t near_max = 2147483647 - 1000;
  o.update({near_max, -near_max});
  // +4096 units on each wheel (the right one mirrored): one wheel turn forward, across the wrap.
  const int32_t wrapped = static_cast<int32_t>(static_cast<uint32_t>(near_max) + 4096u);
  o.update({wrapped, static_cast<int32_t>(static_cast<uint32_t>(-near_max) - 4096u)});
  EXPECT_NEAR(o.pose().x, 2 * M_PI * cfg.geometry.wheel_radius, 1e-9);
  EXPECT_NEAR(o.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(o.pose().theta, 0.0, 1e-12);
  const Twist t = o.twist({100, -100});
  EXPECT_NEAR(t.vx, 100 * kVelocityUnitRadS * cfg.geometry.wheel_radius, 1e-12);
  EXPECT_NEAR(t.omega, 0.0, 1e-12);
}

TEST(DxlBaseControl, ConfigFromParamsAndIds) {
  const auto c = BaseConfig::fromParams(
      ms::Params::parse("model: cart_pan\nids: [4, 5, 6]\nperiod_s: 0.15\n", "c.yaml"));
  EXPECT_EQ(c.servoName(2), "id 6 (pan)");
  EXPECT_THROW(BaseConfig::fromParams(ms::Params::parse("model: omni3\nids: [1, 2]\n", "c.yaml")),
               ms::ParamError);
  EXPECT_THROW(BaseConfig::fromParams(ms::Params::parse("modle: omni3\n", "c.yaml")),
               ms::ParamError);
  EXPECT_EQ(parseIds("1,2,3"), (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_THROW(parseIds("1,,3"), std::invalid_argument);
  EXPECT_THROW(parseIds("1,300"), std::invalid_argument);
}

// Every shipped base accepts every X-series servo (they share the control table the driver
// uses), e.g. an XC430-W150 (1070) or an XL330-M288 (1200), and only those.
TEST(DxlBaseControl, ShippedParamsAcceptEveryXSeriesModel) {
  for (const char* f : {"omni3.yaml", "diffdrive.yaml", "cart_pan.yaml"}) {
    const auto c = BaseConfig::fromParams(
        ms::Params::load(std::string(MS_SOURCE_DIR) + "/modules/drivers/dynamixel/params/" + f));
    for (const auto& [number, name] : xSeriesModels())
      EXPECT_NE(std::find(c.servo_models.begin(), c.servo_models.end(), number),
                c.servo_models.end())
          << f << ": " << name;
    EXPECT_EQ(c.servo_models.size(), xSeriesModels().size()) << f;
  }
  EXPECT_EQ(modelName(1070), "XC430-W150");
  EXPECT_EQ(modelName(1200), "XL330-M288");
  EXPECT_EQ(modelName(350), "");  // XL-320: another control table
}
