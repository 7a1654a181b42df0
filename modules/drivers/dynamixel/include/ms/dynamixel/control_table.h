// The X-series control table subset motionstack uses (ROBOTIS e-manual, XM430/XL430/XM540
// "Control Table"): addresses, sizes and units.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ms::dxl {

namespace addr {
constexpr uint16_t kModelNumber = 0;            // 2 bytes, EEPROM
constexpr uint16_t kFirmwareVersion = 6;        // 1
constexpr uint16_t kId = 7;                     // 1
constexpr uint16_t kBaudRate = 8;               // 1
constexpr uint16_t kOperatingMode = 11;         // 1 (1 = velocity control)
constexpr uint16_t kVelocityLimit = 44;         // 4, units of 0.229 rpm
constexpr uint16_t kTorqueEnable = 64;          // 1 (RAM starts here)
constexpr uint16_t kLed = 65;                   // 1
constexpr uint16_t kHardwareErrorStatus = 70;   // 1
constexpr uint16_t kGoalVelocity = 104;         // 4, signed, 0.229 rpm
constexpr uint16_t kProfileAcceleration = 108;  // 4, 214.577 rev/min^2 in velocity mode
constexpr uint16_t kProfileVelocity = 112;      // 4
constexpr uint16_t kPresentVelocity = 128;      // 4, signed, 0.229 rpm
constexpr uint16_t kPresentPosition = 132;      // 4, signed, 4096 per revolution
constexpr uint16_t kPresentTemperature = 146;   // 1
constexpr uint16_t kRamStart = 64;              // writes below need torque off
}  // namespace addr

constexpr uint8_t kVelocityMode = 1;
constexpr double kVelocityUnitRpm = 0.229;
constexpr double kVelocityUnitRadS = kVelocityUnitRpm * 2.0 * 3.14159265358979323846 / 60.0;
constexpr double kPositionUnitsPerRev = 4096.0;
constexpr double kRadPerPositionUnit = 2.0 * 3.14159265358979323846 / kPositionUnitsPerRev;
constexpr double kProfileAccelUnitRadS2 = 214.577 * 2.0 * 3.14159265358979323846 / 3600.0;

/// Hardware Error Status (address 70) bits.
enum HardwareError : uint8_t {
  kHwInputVoltage = 0x01,
  kHwOverheating = 0x04,
  kHwMotorEncoder = 0x08,
  kHwElectricalShock = 0x10,
  kHwOverload = 0x20,
};
/// "overload, overheating" for the set bits ("none" for 0).
std::string hardwareErrorNames(uint8_t status);

/// Model numbers of the X-series servos a wheel base uses; name "" when unknown.
std::string modelName(uint16_t model_number);
/// Model numbers and names of the X series (same control table as used here).
const std::vector<std::pair<uint16_t, const char*>>& xSeriesModels();

}  // namespace ms::dxl
