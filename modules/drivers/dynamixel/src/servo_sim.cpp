#include "ms/dynamixel/servo_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "ms/dynamixel/control_table.h"

namespace ms::dxl {

namespace {
void put32(std::array<uint8_t, 256>& t, uint16_t a, uint32_t v) {
  for (int i = 0; i < 4; ++i) t[a + i] = static_cast<uint8_t>((v >> (8 * i)) & 0xFF);
}
bool overlaps(uint16_t a, std::size_t n, uint16_t reg, std::size_t size) {
  return a < reg + size && reg < a + n;
}
}  // namespace

ServoSim::ServoSim(uint8_t id, const ServoConfig& cfg) : id_(id), cfg_(cfg) {
  reboot();
}

uint32_t ServoSim::reg32(uint16_t a) const {
  return getU32(&table_[a]);
}

void ServoSim::reboot() {
  const uint8_t mode = table_[addr::kOperatingMode];
  const uint32_t vlimit =
      table_[0] || table_[1] ? reg32(addr::kVelocityLimit) : cfg_.velocity_limit;
  const uint32_t pos_keep = reg32(addr::kPresentPosition);
  table_.fill(0);
  table_[0] = static_cast<uint8_t>(cfg_.model_number & 0xFF);
  table_[1] = static_cast<uint8_t>(cfg_.model_number >> 8);
  table_[addr::kFirmwareVersion] = cfg_.firmware;
  table_[addr::kId] = id_;
  table_[addr::kBaudRate] = 1;                     // 57600
  table_[addr::kOperatingMode] = mode ? mode : 3;  // factory default: position mode
  put32(table_, addr::kVelocityLimit, vlimit);
  put32(table_, addr::kPresentPosition, pos_keep);
  table_[addr::kPresentTemperature] = 30;
  vel_ = 0;
}

void ServoSim::setHardwareError(uint8_t bits) {
  table_[addr::kHardwareErrorStatus] = bits;
  if (bits) table_[addr::kTorqueEnable] = 0;
}

uint8_t ServoSim::write(uint16_t a, const std::vector<uint8_t>& d) {
  const std::size_t n = d.size();
  if (n == 0 || a + n > table_.size()) return kErrDataLength;
  // Read-only registers.
  if (overlaps(a, n, 0, 7) || overlaps(a, n, addr::kHardwareErrorStatus, 1) ||
      overlaps(a, n, 120, 27))
    return kErrAccess;
  // EEPROM area only with torque off.
  if (a < addr::kRamStart && torque()) return kErrAccess;
  if (overlaps(a, n, addr::kId, 1)) return kErrAccess;  // ID changes are not emulated
  std::array<uint8_t, 256> t = table_;
  std::copy(d.begin(), d.end(), t.begin() + a);
  if (overlaps(a, n, addr::kOperatingMode, 1)) {
    const uint8_t m = t[addr::kOperatingMode];
    if (m != 0 && m != 1 && m != 3 && m != 4 && m != 5 && m != 16) return kErrDataRange;
  }
  if (overlaps(a, n, addr::kTorqueEnable, 1) && t[addr::kTorqueEnable] > 1) return kErrDataRange;
  if (overlaps(a, n, addr::kTorqueEnable, 1) && t[addr::kTorqueEnable] && hardwareError())
    return kErrResultFail | statusFlags();  // a faulted servo needs a reboot
  if (overlaps(a, n, addr::kGoalVelocity, 4)) {
    const int32_t g = static_cast<int32_t>(getU32(&t[addr::kGoalVelocity]));
    if (std::abs(static_cast<long>(g)) > static_cast<long>(getU32(&t[addr::kVelocityLimit])))
      return kErrDataLimit;
  }
  table_ = t;
  return kErrNone;
}

uint8_t ServoSim::read(uint16_t a, uint16_t length, std::vector<uint8_t>* data) const {
  if (length == 0 || a + length > table_.size()) return kErrDataLength;
  data->assign(table_.begin() + a, table_.begin() + a + length);
  return kErrNone;
}

void ServoSim::syncPresent() {
  const double units = vel_ / kVelocityUnitRadS;
  put32(table_, addr::kPresentVelocity,
        static_cast<uint32_t>(static_cast<int32_t>(std::lround(units))));
  const double p = std::round(pos_ / kRadPerPositionUnit);
  // Present Position is a 32-bit counter in velocity mode (wraps like the servo's).
  const int64_t pi = static_cast<int64_t>(std::fmod(p, 4294967296.0));
  put32(table_, addr::kPresentPosition, static_cast<uint32_t>(pi));
}

void ServoSim::step(double dt) {
  double target = 0;
  if (torque() && table_[addr::kOperatingMode] == kVelocityMode)
    target = goalVelocity() * kVelocityUnitRadS;
  // First-order motor, its rate of change bounded by Profile Acceleration (0 = unlimited).
  double dv = (target - vel_) * (1 - std::exp(-dt / cfg_.tau_s));
  const uint32_t pa = reg32(addr::kProfileAcceleration);
  if (pa > 0 && torque()) {
    const double amax = pa * kProfileAccelUnitRadS2 * dt;
    dv = std::clamp(dv, -amax, amax);
  }
  const double v0 = vel_;
  vel_ += dv;
  pos_ += 0.5 * (v0 + vel_) * dt;
  syncPresent();
}

ServoBusSim::ServoBusSim(const std::vector<uint8_t>& ids, const ServoConfig& cfg) {
  for (uint8_t id : ids) servos_.emplace_back(id, cfg);
}

ServoSim* ServoBusSim::servo(uint8_t id) {
  for (auto& s : servos_)
    if (s.id() == id) return &s;
  return nullptr;
}

void ServoBusSim::step(double dt) {
  for (auto& s : servos_) s.step(dt);
}

std::vector<std::vector<uint8_t>> ServoBusSim::handle(const Packet& in) {
  std::vector<std::vector<uint8_t>> out;
  auto alive = [&](ServoSim* s) { return s && !dead(s->id()); };
  const auto& p = in.params;
  switch (in.instruction) {
    case kPing: {
      auto reply = [&](ServoSim& s) {
        std::vector<uint8_t> d;
        putU16(&d, static_cast<uint16_t>(s.reg8(0) | (s.reg8(1) << 8)));
        d.push_back(s.reg8(addr::kFirmwareVersion));
        out.push_back(encodeStatus(s.id(), s.statusFlags(), d));
      };
      if (in.id == kBroadcastId) {
        for (auto& s : servos_)
          if (alive(&s)) reply(s);
      } else if (ServoSim* s = servo(in.id); alive(s)) {
        reply(*s);
      }
      break;
    }
    case kRead: {
      ServoSim* s = servo(in.id);
      if (!alive(s)) break;
      if (p.size() != 4) {
        out.push_back(encodeStatus(s->id(), kErrDataLength | s->statusFlags(), {}));
        break;
      }
      std::vector<uint8_t> d;
      const uint8_t e = s->read(getU16(&p[0]), getU16(&p[2]), &d);
      out.push_back(encodeStatus(s->id(), e | s->statusFlags(), e ? std::vector<uint8_t>{} : d));
      break;
    }
    case kWrite: {
      ServoSim* s = servo(in.id);
      if (!alive(s)) break;
      if (p.size() < 3) {
        out.push_back(encodeStatus(s->id(), kErrDataLength | s->statusFlags(), {}));
        break;
      }
      const uint8_t e = s->write(getU16(&p[0]), std::vector<uint8_t>(p.begin() + 2, p.end()));
      out.push_back(encodeStatus(s->id(), e | s->statusFlags(), {}));
      break;
    }
    case kReboot: {
      ServoSim* s = servo(in.id);
      if (!alive(s)) break;
      s->reboot();
      out.push_back(encodeStatus(s->id(), 0, {}));
      break;
    }
    case kSyncRead: {
      if (in.id != kBroadcastId || p.size() < 5) break;
      // A cycle is a Sync Read naming every servo of the bus (a driver's per-period read);
      // a retry of the servos that did not answer is not a new cycle.
      if (p.size() - 4 >= servos_.size()) ++sync_reads_;
      const uint16_t a = getU16(&p[0]), n = getU16(&p[2]);
      for (std::size_t i = 4; i < p.size(); ++i) {
        ServoSim* s = servo(p[i]);
        if (!alive(s)) continue;
        std::vector<uint8_t> d;
        const uint8_t e = s->read(a, n, &d);
        out.push_back(encodeStatus(s->id(), e | s->statusFlags(), e ? std::vector<uint8_t>{} : d));
      }
      break;
    }
    case kSyncWrite: {
      if (in.id != kBroadcastId || p.size() < 5) break;
      ++sync_writes_;
      const uint16_t a = getU16(&p[0]), n = getU16(&p[2]);
      if (n == 0) break;
      for (std::size_t i = 4; i + n < p.size(); i += 1u + n) {
        ServoSim* s = servo(p[i]);
        if (!alive(s)) continue;
        s->write(a, std::vector<uint8_t>(p.begin() + static_cast<long>(i) + 1,
                                         p.begin() + static_cast<long>(i) + 1 + n));
      }
      break;
    }
    default:
      if (ServoSim* s = servo(in.id); alive(s))
        out.push_back(encodeStatus(s->id(), kErrInstruction | s->statusFlags(), {}));
  }
  return out;
}

}  // namespace ms::dxl
