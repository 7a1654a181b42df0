#include "ms/channel_filter.h"

#include <sys/socket.h>

#include <cstdint>

namespace ms {

namespace {
constexpr unsigned kAccept = 0xffffffffu;  // keep the whole datagram
constexpr std::size_t kMaxChannel = 63;    // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr std::size_t kMaxInsns = 4096;    // BPF_MAXINSNS

sock_filter stmt(uint16_t code, uint32_t k) {
  return sock_filter{code, 0, 0, k};
}
sock_filter jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) {
  return sock_filter{code, jt, jf, k};
}
}  // namespace

std::vector<sock_filter> lcmChannelFilter(const std::vector<std::string>& channels) {
  const uint32_t name_at = kUdpHeaderSize + kLcmShortHeaderSize;
  std::vector<sock_filter> prog;
  // 0: the magic; not a short message: pass (fragments carry no channel after the first).
  prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, kUdpHeaderSize));
  prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, kLcmMagicShort, 1, 0));
  prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
  for (const auto& ch : channels) {
    if (ch.empty() || ch.size() > kMaxChannel) return {};
    // The name and its terminating NUL, in loads of 4, 2 or 1 literal bytes; a '.' is any
    // byte but NUL (the name would end there).
    std::string bytes = ch;
    bytes.push_back('\0');
    std::vector<sock_filter> block;
    std::vector<bool> fail_on_true;  // per instruction: which branch leaves the block
    std::size_t k = 0;
    while (k < bytes.size()) {
      if (bytes[k] == '.') {
        block.push_back(stmt(BPF_LD | BPF_B | BPF_ABS, name_at + static_cast<uint32_t>(k)));
        fail_on_true.push_back(false);
        block.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, 0, 0, 0));
        fail_on_true.push_back(true);
        ++k;
        continue;
      }
      std::size_t run = 0;
      while (k + run < bytes.size() && bytes[k + run] != '.' && run < 4) ++run;
      const std::size_t w = run >= 4 ? 4 : run >= 2 ? 2 : 1;
      uint32_t v = 0;
      for (std::size_t i = 0; i < w; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[k + i]);
      const uint16_t size = w == 4 ? BPF_W : w == 2 ? BPF_H : BPF_B;
      block.push_back(stmt(BPF_LD | size | BPF_ABS, name_at + static_cast<uint32_t>(k)));
      fail_on_true.push_back(false);
      block.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, v, 0, 0));
      fail_on_true.push_back(false);
      k += w;
    }
    // Every failed comparison jumps to the next block (just after this block's accept).
    const std::size_t next = block.size() + 1;
    for (std::size_t j = 0; j < block.size(); ++j) {
      if (BPF_CLASS(block[j].code) != BPF_JMP) continue;
      const std::size_t off = next - (j + 1);
      if (off > 255) return {};
      if (fail_on_true[j])
        block[j].jt = static_cast<uint8_t>(off);
      else
        block[j].jf = static_cast<uint8_t>(off);
    }
    block.push_back(stmt(BPF_RET | BPF_K, kAccept));
    prog.insert(prog.end(), block.begin(), block.end());
    if (prog.size() + 1 > kMaxInsns) return {};
  }
  prog.push_back(stmt(BPF_RET | BPF_K, 0));  // a short message of no listed channel
  return prog;
}

bool attachChannelFilter(int fd, const std::vector<std::string>& channels) {
  std::vector<sock_filter> prog = lcmChannelFilter(channels);
  if (prog.empty()) {
    detachChannelFilter(fd);
    return false;
  }
  sock_fprog fp{};
  fp.len = static_cast<unsigned short>(prog.size());
  fp.filter = prog.data();
  if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fp, sizeof fp) != 0) {
    detachChannelFilter(fd);
    return false;
  }
  return true;
}

void detachChannelFilter(int fd) {
  int dummy = 0;
  setsockopt(fd, SOL_SOCKET, SO_DETACH_FILTER, &dummy, sizeof dummy);
}

}  // namespace ms
