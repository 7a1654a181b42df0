// Detects a second publisher of the arbiter's own ACTUATION channel (issue 16.4: two stacks
// on one URL answer every STATE twice, and the robot takes whichever arrives first). The
// arbiter also receives its own publications (multicast loopback), so per tick it hears at
// most as many ACTUATIONs as it sent; one more means another process publishes them. Pure.
#pragma once
#include <cstdint>
#include <map>

namespace ms::arbiter {

class PublisherCheck {
 public:
  /// This process published an ACTUATION answering `ref_utime`.
  void onSent(int64_t ref_utime) {
    ++ticks_[ref_utime].sent;
    trim();
  }
  /// An ACTUATION answering `ref_utime` was received. True when it cannot be one of ours
  /// (more received than sent so far for that tick).
  bool onReceived(int64_t ref_utime) {
    Count& c = ticks_[ref_utime];
    ++c.received;
    trim();
    if (c.received - c.foreign <= c.sent) return false;
    ++c.foreign;  // our own echo arriving after it is then not counted again
    ++foreign_;
    return true;
  }
  /// ACTUATIONs received that this process did not send.
  long foreign() const { return foreign_; }

 private:
  struct Count {
    int sent = 0, received = 0, foreign = 0;
  };
  void trim() {
    while (ticks_.size() > kKeep) ticks_.erase(ticks_.begin());
  }
  static constexpr std::size_t kKeep = 256;  // recent ticks (loopback arrives within one)
  std::map<int64_t, Count> ticks_;
  long foreign_ = 0;
};

}  // namespace ms::arbiter
