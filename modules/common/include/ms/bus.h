// ms::Bus: LCM over the placed ports of one base URL (lcm_url.h "Channel placement").
//
// A drop-in for the part of lcm::LCM motionstack uses (publish, subscribe,
// subscribeFunction, unsubscribe, handle, handleTimeout, good): each call goes to the LCM
// instance of the port where its channel lives, created on first use. A subscription to a
// pattern (".*", "r1\\..*") is made on every port of the base. handleTimeout() polls the
// instances that have subscriptions together. Typed publish encodes into a buffer reused
// across messages (lcm::LCM::publish allocates one per message).
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ms/lcm_url.h"

namespace ms {

class Bus {
 public:
  /// `base_url` empty: ms::defaultUrl(). recv_buf_size is added to every port's URL.
  explicit Bus(const std::string& base_url = "");
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// The world port's instance opened (every other port is opened on first use; a failure
  /// there is printed and makes that publish/subscribe fail).
  bool good() const;
  const std::string& url() const { return base_; }
  /// The URL where `channel` lives.
  std::string urlOf(const std::string& channel) const;
  /// The instance of the port where `channel` lives (nullptr if it cannot be opened).
  lcm::LCM* at(const std::string& channel);

  template <class T>
  int publish(const std::string& channel, const T* msg) {
    const int n = msg->getEncodedSize();
    if (n < 0) return -1;
    if (buf_.size() < static_cast<std::size_t>(n)) buf_.resize(static_cast<std::size_t>(n));
    if (msg->encode(buf_.data(), 0, n) < 0) return -1;
    return publish(channel, buf_.data(), static_cast<unsigned>(n));
  }
  int publish(const std::string& channel, const void* data, unsigned len);

  /// Same arguments as lcm::LCM::subscribe / subscribeFunction.
  template <class... A>
  lcm::Subscription* subscribe(const std::string& channel, A&&... a) {
    return subscribeWith(channel, [&](lcm::LCM& l) { return l.subscribe(channel, a...); });
  }
  template <class... A>
  lcm::Subscription* subscribeFunction(const std::string& channel, A&&... a) {
    return subscribeWith(channel, [&](lcm::LCM& l) { return l.subscribeFunction(channel, a...); });
  }
  int unsubscribe(lcm::Subscription* s);
  /// Queue capacity given to every subscription made from now on (-1: LCM's default of 30,
  /// 0: unlimited). A caller may still set a subscription's own with setQueueCapacity().
  void setDefaultQueueCapacity(int n) { default_capacity_ = n; }

  /// Waits up to timeout_ms for a message on any subscribed port and dispatches what is
  /// ready (at most one message per port). >0 handled, 0 timed out, <0 error.
  int handleTimeout(int timeout_millis);
  int handle() { return handleTimeout(-1); }

 private:
  struct Port {
    std::unique_ptr<lcm::LCM> lcm;
    int subs = 0;
    int fd = -1;
  };
  Port* port(int offset);
  template <class F>
  lcm::Subscription* subscribeWith(const std::string& channel, F&& make);
  lcm::Subscription* added(Port* p, lcm::Subscription* s);

  std::string base_;
  bool placed_ = false;
  std::map<int, Port> ports_;
  // Subscription handed out -> every (port, subscription) behind it.
  std::map<lcm::Subscription*, std::vector<std::pair<Port*, lcm::Subscription*>>> subs_;
  std::vector<uint8_t> buf_;
  int default_capacity_ = -1;
};

template <class F>
lcm::Subscription* Bus::subscribeWith(const std::string& channel, F&& make) {
  std::vector<int> offsets;
  if (!placed_)
    offsets = {0};
  else if (isChannelPattern(channel))
    offsets = allOffsets(base_);
  else
    offsets = {channelOffset(channel)};
  lcm::Subscription* first = nullptr;
  std::vector<std::pair<Port*, lcm::Subscription*>> all;
  for (int off : offsets) {
    Port* p = port(off);
    if (!p) continue;
    lcm::Subscription* s = added(p, make(*p->lcm));
    if (!s) continue;
    if (!first) first = s;
    all.emplace_back(p, s);
  }
  if (first) subs_[first] = std::move(all);
  return first;
}

}  // namespace ms
