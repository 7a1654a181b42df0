// Slamtec RPLIDAR A1/A2 serial protocol (the RPLIDAR SDK's rplidar_cmd.h / protocol
// description): requests A5 CMD [SIZE PAYLOAD CHECKSUM] (checksum = XOR of every byte
// before it, payload only for commands with bit 7 set); response descriptor A5 5A
// LEN(30 bits) MODE(2 bits) TYPE; GET_INFO (20 bytes), GET_HEALTH (3 bytes), SCAN
// (a stream of 5-byte measurement nodes: byte 0 = quality << 2 | !S << 1 | S with S the
// start-of-revolution flag; bytes 1-2 = angle_q6 << 1 | C with check bit C = 1, angle in
// 1/64 degree, clockwise seen from above; bytes 3-4 = distance in 1/4 mm, 0 = no return).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace ms::rplidar {

constexpr uint8_t kSyncByte = 0xA5;
constexpr uint8_t kSyncByte2 = 0x5A;

enum Command : uint8_t {
  kStop = 0x25,
  kReset = 0x40,
  kScan = 0x20,
  kForceScan = 0x21,
  kGetInfo = 0x50,
  kGetHealth = 0x52,
  kExpressScan = 0x82,
  kSetMotorPwm = 0xF0,      // payload: u16 PWM (A2/A3 accessory board; 0 stops the motor)
  kGetAccBoardFlag = 0xFF,  // payload: u32 reserved (0); answer: u32 flags
};
enum AnswerType : uint8_t {
  kAnsDevInfo = 0x04,
  kAnsDevHealth = 0x06,
  kAnsMeasurement = 0x81,
  kAnsAccBoardFlag = 0xFF,
};
/// Bit 0 of the accessory board flags: the motor speed is set by kSetMotorPwm (A2/A3);
/// without it (A1, or no answer) the USB adapter's DTR line switches the motor.
constexpr uint32_t kAccBoardMotorCtrl = 0x1;
constexpr uint16_t kDefaultMotorPwm = 660;  // the SDK's default speed
std::vector<uint8_t> motorPwmRequest(uint16_t pwm);
enum HealthStatus : uint8_t { kHealthGood = 0, kHealthWarning = 1, kHealthError = 2 };

std::vector<uint8_t> request(uint8_t cmd, const std::vector<uint8_t>& payload = {});

struct Descriptor {
  uint32_t length = 0;  // 30 bits
  uint8_t mode = 0;     // 0 single response, 1 multiple (a stream)
  uint8_t type = 0;
};
std::vector<uint8_t> encodeDescriptor(const Descriptor& d);
/// Decodes 7 bytes; false when the sync bytes are wrong.
bool decodeDescriptor(const uint8_t* p, Descriptor* d);

struct DeviceInfo {
  uint8_t model = 0, firmware_minor = 0, firmware_major = 0, hardware = 0;
  std::array<uint8_t, 16> serial{};
  std::string serialHex() const;
};
std::vector<uint8_t> encodeInfo(const DeviceInfo& i);
DeviceInfo decodeInfo(const uint8_t* p20);

struct Health {
  uint8_t status = kHealthGood;
  uint16_t error_code = 0;
};
std::vector<uint8_t> encodeHealth(const Health& h);
Health decodeHealth(const uint8_t* p3);

struct Node {
  bool start = false;      // first node of a revolution
  uint8_t quality = 0;     // 0..63
  double angle_deg = 0;    // clockwise from the lidar's front, [0, 360)
  double distance_mm = 0;  // 0 = no return
};
std::array<uint8_t, 5> encodeNode(const Node& n);
/// False when the sync bits are not complementary or the check bit is 0.
bool decodeNode(const uint8_t* p, Node* n);

/// Measurement stream after a SCAN descriptor: resynchronises after garbage or a torn
/// node by dropping one byte at a time until a node's bits check again.
class NodeStream {
 public:
  void feed(const uint8_t* data, std::size_t n) { buf_.insert(buf_.end(), data, data + n); }
  bool next(Node* out);
  long bad() const { return bad_; }
  void clear() {
    buf_.clear();
    have_last_ = false;
  }

 private:
  std::deque<uint8_t> buf_;
  long bad_ = 0;
  bool have_last_ = false;
  double last_angle_ = 0;
  int implausible_ = 0;
};

/// Host requests as the device sees them (for the emulator).
class RequestParser {
 public:
  void feed(const uint8_t* data, std::size_t n) { buf_.insert(buf_.end(), data, data + n); }
  /// Next complete request with a good checksum.
  bool next(uint8_t* cmd, std::vector<uint8_t>* payload);
  long bad() const { return bad_; }

 private:
  std::deque<uint8_t> buf_;
  long bad_ = 0;
};

}  // namespace ms::rplidar
