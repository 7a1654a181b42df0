#include "ms/bus.h"

#include <poll.h>

#include <cerrno>
#include <cstdio>

namespace ms {

Bus::Bus(const std::string& base_url)
    : base_(withRecvBuf(base_url.empty() ? defaultUrl() : base_url)),
      placed_(placementEnabled(base_)) {
  port(0);
}

Bus::~Bus() = default;

bool Bus::good() const {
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
  Port* p = port(placed_ ? channelOffset(channel) : 0);
  return p ? p->lcm.get() : nullptr;
}

int Bus::publish(const std::string& channel, const void* data, unsigned len) {
  lcm::LCM* l = at(channel);
  return l ? l->publish(channel, data, len) : -1;
}

lcm::Subscription* Bus::added(Port* p, lcm::Subscription* s) {
  if (!s) return nullptr;
  if (default_capacity_ >= 0) s->setQueueCapacity(default_capacity_);
  if (p->subs++ == 0) p->fd = p->lcm->getFileno();
  return s;
}

int Bus::unsubscribe(lcm::Subscription* s) {
  auto it = subs_.find(s);
  if (it == subs_.end()) return -1;
  int rc = 0;
  for (auto& [p, sub] : it->second) {
    if (p->lcm->unsubscribe(sub) != 0) rc = -1;
    --p->subs;
  }
  subs_.erase(it);
  return rc;
}

int Bus::handleTimeout(int timeout_millis) {
  // The common case (one port with subscriptions) costs what lcm::LCM's own does.
  Port* only = nullptr;
  int active = 0;
  for (auto& [off, p] : ports_)
    if (p.lcm && p.subs > 0) {
      only = &p;
      ++active;
    }
  if (active == 0) {
    Port* w = port(0);
    if (!w) return -1;
    return w->lcm->handleTimeout(timeout_millis < 0 ? 1000 : timeout_millis) < 0 ? -1 : 0;
  }
  if (active == 1) {
    if (timeout_millis < 0) return only->lcm->handle() == 0 ? 1 : -1;
    return only->lcm->handleTimeout(timeout_millis);
  }
  std::vector<pollfd> fds;
  std::vector<Port*> who;
  fds.reserve(static_cast<std::size_t>(active));
  for (auto& [off, p] : ports_)
    if (p.lcm && p.subs > 0 && p.fd >= 0) {
      fds.push_back({p.fd, POLLIN, 0});
      who.push_back(&p);
    }
  int n = poll(fds.data(), fds.size(), timeout_millis);
  if (n < 0) return errno == EINTR ? 0 : -1;
  if (n == 0) return 0;
  int handled = 0;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (!(fds[i].revents & (POLLIN | POLLERR | POLLHUP))) continue;
    if (who[i]->lcm->handle() != 0) return -1;
    ++handled;
  }
  return handled;
}

}  // namespace ms
