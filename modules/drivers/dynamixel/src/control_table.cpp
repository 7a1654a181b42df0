#include "ms/dynamixel/control_table.h"

namespace ms::dxl {

std::string hardwareErrorNames(uint8_t status) {
  if (status == 0) return "none";
  std::string out;
  auto add = [&](uint8_t bit, const char* name) {
    if (!(status & bit)) return;
    if (!out.empty()) out += ", ";
    out += name;
    status = static_cast<uint8_t>(status & ~bit);
  };
  add(kHwInputVoltage, "input voltage error");
  add(kHwOverheating, "overheating");
  add(kHwMotorEncoder, "motor encoder error");
  add(kHwElectricalShock, "electrical shock");
  add(kHwOverload, "overload");
  if (status) {
    if (!out.empty()) out += ", ";
    out += "unknown bits 0x" + std::to_string(status);
  }
  return out;
}

// The X series (Protocol 2.0): every model shares the control-table addresses used here
// (operating mode 11, velocity limit 44, torque 64, hardware error 70, goal velocity 104,
// present velocity 128 and position 132) and the 0.229 rpm velocity unit.
const std::vector<std::pair<uint16_t, const char*>>& xSeriesModels() {
  static const std::vector<std::pair<uint16_t, const char*>> kModels = {
      {1000, "XH430-W350"},  {1010, "XH430-W210"},  {1020, "XM430-W350"}, {1030, "XM430-W210"},
      {1040, "XH430-V350"},  {1050, "XH430-V210"},  {1060, "XL430-W250"}, {1070, "XC430-W150"},
      {1080, "XC430-W240"},  {1090, "2XL430-W250"}, {1100, "XH540-W270"}, {1110, "XH540-W150"},
      {1120, "XM540-W270"},  {1130, "XM540-W150"},  {1140, "XH540-V270"}, {1150, "XH540-V150"},
      {1160, "2XC430-W250"}, {1170, "XW540-T260"},  {1180, "XW540-T140"}, {1190, "XL330-M077"},
      {1200, "XL330-M288"},  {1210, "XC330-T181"},  {1220, "XC330-T288"}, {1230, "XC330-M181"},
      {1240, "XC330-M288"},  {1270, "XW430-T333"},  {1280, "XW430-T200"},
  };
  return kModels;
}

std::string modelName(uint16_t m) {
  for (const auto& [number, name] : xSeriesModels())
    if (number == m) return name;
  return "";
}

}  // namespace ms::dxl
