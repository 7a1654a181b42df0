#include "ms/rplidar/protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ms::rplidar {

std::vector<uint8_t> request(uint8_t cmd, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out = {kSyncByte, cmd};
  if (cmd & 0x80) {
    out.push_back(static_cast<uint8_t>(payload.size()));
    out.insert(out.end(), payload.begin(), payload.end());
    uint8_t x = 0;
    for (uint8_t b : out) x ^= b;
    out.push_back(x);
  }
  return out;
}

std::vector<uint8_t> motorPwmRequest(uint16_t pwm) {
  return request(kSetMotorPwm, {static_cast<uint8_t>(pwm & 0xFF), static_cast<uint8_t>(pwm >> 8)});
}

std::vector<uint8_t> encodeDescriptor(const Descriptor& d) {
  const uint32_t v = (d.length & 0x3FFFFFFF) | (static_cast<uint32_t>(d.mode & 3) << 30);
  return {kSyncByte,
          kSyncByte2,
          static_cast<uint8_t>(v & 0xFF),
          static_cast<uint8_t>((v >> 8) & 0xFF),
          static_cast<uint8_t>((v >> 16) & 0xFF),
          static_cast<uint8_t>(v >> 24),
          d.type};
}

bool decodeDescriptor(const uint8_t* p, Descriptor* d) {
  if (p[0] != kSyncByte || p[1] != kSyncByte2) return false;
  const uint32_t v = p[2] | (p[3] << 8) | (p[4] << 16) | (static_cast<uint32_t>(p[5]) << 24);
  d->length = v & 0x3FFFFFFF;
  d->mode = static_cast<uint8_t>(v >> 30);
  d->type = p[6];
  return true;
}

std::string DeviceInfo::serialHex() const {
  std::string s;
  char b[3];
  for (uint8_t x : serial) {
    std::snprintf(b, sizeof b, "%02X", x);
    s += b;
  }
  return s;
}

std::vector<uint8_t> encodeInfo(const DeviceInfo& i) {
  std::vector<uint8_t> out(20);
  out[0] = i.model;
  out[1] = i.firmware_minor;
  out[2] = i.firmware_major;
  out[3] = i.hardware;
  for (int k = 0; k < 16; ++k) out[4 + k] = i.serial[k];
  return out;
}

DeviceInfo decodeInfo(const uint8_t* p) {
  DeviceInfo i;
  i.model = p[0];
  i.firmware_minor = p[1];
  i.firmware_major = p[2];
  i.hardware = p[3];
  for (int k = 0; k < 16; ++k) i.serial[k] = p[4 + k];
  return i;
}

std::vector<uint8_t> encodeHealth(const Health& h) {
  return {h.status, static_cast<uint8_t>(h.error_code & 0xFF),
          static_cast<uint8_t>(h.error_code >> 8)};
}

Health decodeHealth(const uint8_t* p) {
  Health h;
  h.status = p[0];
  h.error_code = static_cast<uint16_t>(p[1] | (p[2] << 8));
  return h;
}

std::array<uint8_t, 5> encodeNode(const Node& n) {
  const uint8_t s = n.start ? 1 : 0;
  double a = std::fmod(n.angle_deg, 360.0);
  if (a < 0) a += 360.0;
  const uint16_t q6 = static_cast<uint16_t>(std::lround(a * 64.0) & 0x7FFF);
  const double dq = std::clamp(n.distance_mm * 4.0, 0.0, 65535.0);
  const uint16_t d = static_cast<uint16_t>(std::lround(dq));
  const uint16_t ac = static_cast<uint16_t>((q6 << 1) | 1);
  return {static_cast<uint8_t>(((n.quality & 0x3F) << 2) | ((s ^ 1) << 1) | s),
          static_cast<uint8_t>(ac & 0xFF), static_cast<uint8_t>(ac >> 8),
          static_cast<uint8_t>(d & 0xFF), static_cast<uint8_t>(d >> 8)};
}

bool decodeNode(const uint8_t* p, Node* n) {
  const uint8_t s = p[0] & 1, sbar = (p[0] >> 1) & 1;
  if (s == sbar) return false;
  if (!(p[1] & 1)) return false;
  n->start = s;
  n->quality = static_cast<uint8_t>(p[0] >> 2);
  n->angle_deg = ((p[1] | (p[2] << 8)) >> 1) / 64.0;
  n->distance_mm = (p[3] | (p[4] << 8)) / 4.0;
  return n->angle_deg < 360.0;
}

bool NodeStream::next(Node* out) {
  while (buf_.size() >= 5) {
    uint8_t b[5];
    for (int i = 0; i < 5; ++i) b[i] = buf_[i];
    bool ok = decodeNode(b, out);
    // Two check bits let a misaligned frame through one time in four: also require the
    // angle to advance as a spinning head's does (unless we lost track of it).
    if (ok && have_last_ && implausible_ < 8) {
      const double d = out->angle_deg - last_angle_;
      const bool plausible =
          out->start ? (out->angle_deg < 45 || out->angle_deg > 315) : (d > -2.0 && d < 45.0);
      if (!plausible) {
        ok = false;
        ++implausible_;
      }
    }
    if (ok) {
      buf_.erase(buf_.begin(), buf_.begin() + 5);
      have_last_ = true;
      last_angle_ = out->angle_deg;
      implausible_ = 0;
      return true;
    }
    buf_.pop_front();
    ++bad_;
  }
  return false;
}

bool RequestParser::next(uint8_t* cmd, std::vector<uint8_t>* payload) {
  while (!buf_.empty()) {
    if (buf_[0] != kSyncByte) {
      buf_.pop_front();
      ++bad_;
      continue;
    }
    if (buf_.size() < 2) return false;
    const uint8_t c = buf_[1];
    if (!(c & 0x80)) {
      *cmd = c;
      payload->clear();
      buf_.erase(buf_.begin(), buf_.begin() + 2);
      return true;
    }
    if (buf_.size() < 3) return false;
    const std::size_t n = buf_[2];
    if (buf_.size() < 4 + n) return false;
    uint8_t x = 0;
    for (std::size_t i = 0; i < 3 + n; ++i) x ^= buf_[i];
    if (x != buf_[3 + n]) {
      buf_.pop_front();
      ++bad_;
      continue;
    }
    *cmd = c;
    payload->assign(buf_.begin() + 3, buf_.begin() + 3 + static_cast<long>(n));
    buf_.erase(buf_.begin(), buf_.begin() + 4 + static_cast<long>(n));
    return true;
  }
  return false;
}

}  // namespace ms::rplidar
