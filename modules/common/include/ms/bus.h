// ms::Bus: LCM over the placed ports of one base URL (lcm_url.h "Channel placement").
//
// A drop-in for the part of lcm::LCM motionstack uses (publish, subscribe,
// subscribeFunction, unsubscribe, handle, handleTimeout, good): each call goes to the LCM
// instance of the port where its channel lives, created on first use. A subscription to a
// pattern (".*", "r1\\..*") is made on every port of the base. handleTimeout() polls the
// instances that have subscriptions together. Typed publish encodes into a buffer reused
// across messages (lcm::LCM::publish allocates one per message).
//
// Threads: publish/subscribe/unsubscribe may be called from any thread, also while another
// thread is in handleTimeout() (as with lcm::LCM); handleTimeout() itself from one thread
// at a time. Handlers run inside handleTimeout() without any Bus lock held, so they may
// publish, subscribe and unsubscribe.
#pragma once

#include <poll.h>

#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <mutex>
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
    std::lock_guard<std::mutex> lk(mu_);
    if (buf_.size() < static_cast<std::size_t>(n)) buf_.resize(static_cast<std::size_t>(n));
    if (msg->encode(buf_.data(), 0, n) < 0) return -1;
    return publishLocked(channel, buf_.data(), static_cast<unsigned>(n));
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
  void setDefaultQueueCapacity(int n) {
    std::lock_guard<std::mutex> lk(mu_);
    default_capacity_ = n;
  }
  /// Patterns subscribed from now on listen on the world port and these robots' ports only
  /// (empty, the default: every port of the base). A recorder that knows the run's robots
  /// (ms-logger --robots, ms-topic --robots) then opens 1 + 2 per robot LCM instances
  /// instead of 63.
  void setPatternRobots(std::vector<std::string> robots) {
    std::lock_guard<std::mutex> lk(mu_);
    pattern_robots_ = std::move(robots);
  }

  /// Waits up to timeout_ms for a message on any subscribed port and dispatches what is
  /// ready (at most one message per port). >0 handled, 0 timed out, <0 error.
  int handleTimeout(int timeout_millis);
  int handle() { return handleTimeout(-1); }
  /// A descriptor that polls readable when a message is waiting on any subscribed port (an
  /// epoll set of the ports' descriptors, kept up to date), for callers that poll the bus
  /// together with their own descriptors: when it is readable, call handleTimeout(0).
  /// -1 on error.
  int getFileno();

 private:
  struct Port {
    std::unique_ptr<lcm::LCM> lcm;
    int subs = 0;
    int fd = -1;
  };
  Port* port(int offset);  // mu_ held
  int publishLocked(const std::string& channel, const void* data, unsigned len);
  template <class F>
  lcm::Subscription* subscribeWith(const std::string& channel, F&& make);
  lcm::Subscription* added(Port* p, lcm::Subscription* s);

  mutable std::mutex mu_;  // ports_, subs_, buf_, the poll set's dirty flag, options
  std::string base_;
  bool placed_ = false;
  std::map<int, Port> ports_;
  // Subscription handed out -> every (port, subscription) behind it.
  std::map<lcm::Subscription*, std::vector<std::pair<Port*, lcm::Subscription*>>> subs_;
  std::vector<uint8_t> buf_;
  int default_capacity_ = -1;
  std::vector<std::string> pattern_robots_;
  // The poll set of the ports with subscriptions, rebuilt only when that set changes.
  std::vector<pollfd> pollfds_;
  std::vector<Port*> pollwho_;
  bool poll_dirty_ = true;
  void rebuildPollSet();
  int epfd_ = -1;                // getFileno()'s epoll set, created on first use
  void watch(Port* p, bool on);  // mu_ held
};

template <class F>
lcm::Subscription* Bus::subscribeWith(const std::string& channel, F&& make) {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<int> offsets;
  if (!placed_)
    offsets = {0};
  else if (isChannelPattern(channel))
    offsets = pattern_robots_.empty() ? allOffsets(base_) : robotOffsets(pattern_robots_);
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
