#include "ms/bus.h"

#include <poll.h>
#include <sys/epoll.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace ms {

Bus::Bus(const std::string& base_url)
    : base_(withRecvBuf(base_url.empty() ? defaultUrl() : base_url)),
      placed_(placementEnabled(base_)) {
  std::lock_guard<std::mutex> lk(mu_);
  port(0);
}

Bus::~Bus() {
  if (epfd_ >= 0) close(epfd_);
}

void Bus::watch(Port* p, bool on) {
  if (epfd_ < 0 || p->fd < 0) return;
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.ptr = p;
  epoll_ctl(epfd_, on ? EPOLL_CTL_ADD : EPOLL_CTL_DEL, p->fd, &ev);
}

int Bus::getFileno() {
  std::lock_guard<std::mutex> lk(mu_);
  if (epfd_ >= 0) return epfd_;
  epfd_ = epoll_create1(EPOLL_CLOEXEC);
  if (epfd_ < 0) return -1;
  for (auto& [off, p] : ports_)
    if (p.lcm && p.subs > 0) watch(&p, true);
  return epfd_;
}

bool Bus::good() const {
  std::lock_guard<std::mutex> lk(mu_);
  auto it = ports_.find(0);
  return it != ports_.end() && it->second.lcm && it->second.lcm->good();
}

std::string Bus::urlOf(const std::string& channel) const {
  return placed_ ? channelUrl(base_, channel) : base_;
}

Bus::Port* Bus::port(int offset) {
  auto it = ports_.find(offset);
  if (it != ports_.end()) return it->second.lcm ? &it->second : nullptr;
  Port& p = ports_[offset];
  const std::string u = urlAtOffset(base_, offset);
  auto l = std::make_unique<lcm::LCM>(u);
  if (!l->good()) {
    std::fprintf(stderr,
                 "error: cannot open LCM on %s (is UDP multicast routed? Fix: ip route add "
                 "224.0.0.0/4 dev lo)\n",
                 u.c_str());
    return nullptr;
  }
  p.lcm = std::move(l);
  return &p;
}

lcm::LCM* Bus::at(const std::string& channel) {
  std::lock_guard<std::mutex> lk(mu_);
  Port* p = port(placed_ ? channelOffset(channel) : 0);
  return p ? p->lcm.get() : nullptr;
}

int Bus::publish(const std::string& channel, const void* data, unsigned len) {
  std::lock_guard<std::mutex> lk(mu_);
  return publishLocked(channel, data, len);
}

int Bus::publishLocked(const std::string& channel, const void* data, unsigned len) {
  Port* p = port(placed_ ? channelOffset(channel) : 0);
  return p ? p->lcm->publish(channel, data, len) : -1;
}

lcm::Subscription* Bus::added(Port* p, lcm::Subscription* s) {
  if (!s) return nullptr;
  if (default_capacity_ >= 0) s->setQueueCapacity(default_capacity_);
  if (p->subs++ == 0) {
    p->fd = p->lcm->getFileno();
    poll_dirty_ = true;
    watch(p, true);
  }
  return s;
}

int Bus::unsubscribe(lcm::Subscription* s) {
  std::lock_guard<std::mutex> lk(mu_);
  auto it = subs_.find(s);
  if (it == subs_.end()) return -1;
  int rc = 0;
  for (auto& [p, sub] : it->second) {
    if (p->lcm->unsubscribe(sub) != 0) rc = -1;
    if (--p->subs == 0) {
      poll_dirty_ = true;
      watch(p, false);
    }
  }
  subs_.erase(it);
  return rc;
}

void Bus::rebuildPollSet() {
  pollfds_.clear();
  pollwho_.clear();
  for (auto& [off, p] : ports_)
    if (p.lcm && p.subs > 0 && p.fd >= 0) {
      pollfds_.push_back({p.fd, POLLIN, 0});
      pollwho_.push_back(&p);
    }
  poll_dirty_ = false;
}

int Bus::handleTimeout(int timeout_millis) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (poll_dirty_) rebuildPollSet();
  }
  // Ports are never erased, so the Port pointers stay valid without the lock; the poll set
  // is only rebuilt here (one thread handles at a time).
  if (pollwho_.empty()) {
    lcm::LCM* w = nullptr;
    {
      std::lock_guard<std::mutex> lk(mu_);
      Port* p = port(0);
      w = p ? p->lcm.get() : nullptr;
    }
    if (!w) return -1;
    return w->handleTimeout(timeout_millis < 0 ? 1000 : timeout_millis) < 0 ? -1 : 0;
  }
  // The common case (one port with subscriptions) costs what lcm::LCM's own does.
  if (pollwho_.size() == 1) {
    if (timeout_millis < 0) return pollwho_[0]->lcm->handle() == 0 ? 1 : -1;
    return pollwho_[0]->lcm->handleTimeout(timeout_millis);
  }
  for (auto& f : pollfds_) f.revents = 0;
  int n = poll(pollfds_.data(), pollfds_.size(), timeout_millis);
  if (n < 0) return errno == EINTR ? 0 : -1;
  if (n == 0) return 0;
  int handled = 0;
  // A handler may subscribe or unsubscribe: that only marks the set dirty (rebuilt at the
  // next call), so this round finishes over the set it polled.
  for (std::size_t i = 0; i < pollfds_.size(); ++i) {
    if (!(pollfds_[i].revents & (POLLIN | POLLERR | POLLHUP))) continue;
    if (pollwho_[i]->lcm->handle() != 0) return -1;
    ++handled;
  }
  return handled;
}

}  // namespace ms
