// Emulated X-series servos on one bus (the core of ms-dxl-emulator, no I/O): answers
// Ping, Read, Write, Sync Read, Sync Write and Reboot on a control-table subset, and moves
// a first-order motor in velocity mode (time constant tau, Profile Acceleration as a rate
// limit, Velocity Limit) whose position is integrated.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "ms/dynamixel/protocol.h"

namespace ms::dxl {

struct ServoConfig {
  uint16_t model_number = 1030;  // XM430-W210
  uint8_t firmware = 46;
  uint32_t velocity_limit = 230;  // 0.229 rpm units (XM430-W210 default)
  double tau_s = 0.03;            // motor velocity time constant
};

class ServoSim {
 public:
  ServoSim(uint8_t id, const ServoConfig& cfg);

  uint8_t id() const { return id_; }
  /// Control table byte access (the emulated registers).
  uint8_t reg8(uint16_t a) const { return table_[a]; }
  uint32_t reg32(uint16_t a) const;
  int32_t goalVelocity() const { return static_cast<int32_t>(reg32(104)); }
  bool torque() const { return table_[64] != 0; }
  double velocity() const { return vel_; }  // rad/s (motor shaft)
  double position() const { return pos_; }  // rad, continuous

  /// Applies a write; returns the status error (0 = accepted).
  uint8_t write(uint16_t address, const std::vector<uint8_t>& data);
  /// Reads; returns the status error (data filled when 0).
  uint8_t read(uint16_t address, uint16_t length, std::vector<uint8_t>* data) const;
  void reboot();
  /// Sets Hardware Error Status bits (torque goes off, as the servo's shutdown does).
  void setHardwareError(uint8_t bits);
  uint8_t hardwareError() const { return table_[70]; }
  /// The error byte of a status packet: alert bit when a hardware error is present.
  uint8_t statusFlags() const { return hardwareError() ? kAlertBit : 0; }

  void step(double dt);

 private:
  void syncPresent();
  uint8_t id_;
  ServoConfig cfg_;
  std::array<uint8_t, 256> table_{};
  double vel_ = 0, pos_ = 0;
};

class ServoBusSim {
 public:
  ServoBusSim(const std::vector<uint8_t>& ids, const ServoConfig& cfg);

  /// Status packets (wire bytes, in reply order) for one instruction packet. A servo that
  /// is `dead` never answers.
  std::vector<std::vector<uint8_t>> handle(const Packet& inst);
  void step(double dt);

  ServoSim* servo(uint8_t id);
  std::vector<ServoSim>& servos() { return servos_; }
  void setDead(uint8_t id, bool dead) { dead_[id] = dead; }
  bool dead(uint8_t id) const {
    auto it = dead_.find(id);
    return it != dead_.end() && it->second;
  }
  /// Cycles: Sync Reads that name every servo of the bus (retries of a subset not counted).
  long syncReads() const { return sync_reads_; }
  long syncWrites() const { return sync_writes_; }

 private:
  std::vector<ServoSim> servos_;
  std::map<uint8_t, bool> dead_;
  long sync_reads_ = 0, sync_writes_ = 0;
};

}  // namespace ms::dxl
