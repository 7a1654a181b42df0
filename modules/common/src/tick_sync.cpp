#include "ms/tick_sync.h"

namespace ms {

TickSync::TickSync(Mode mode, std::vector<std::string> required, std::vector<std::string> optional,
                   FireFn fire, std::string trigger)
    : mode_(mode),
      required_(std::move(required)),
      required_set_(required_.begin(), required_.end()),
      optional_set_(optional.begin(), optional.end()),
      fire_(std::move(fire)),
      trigger_(std::move(trigger)) {
  if (mode_ == Mode::Latest && trigger_.empty() && !required_.empty()) trigger_ = required_[0];
}

void TickSync::addOptional(Inputs* in, int64_t before) const {
  for (const auto& name : optional_set_) {
    auto h = history_.find(name);
    if (h == history_.end()) continue;
    // Exact mode: strictly earlier utime. Latest mode: anything up to now.
    auto it = mode_ == Mode::Exact ? h->second.lower_bound(before) : h->second.upper_bound(before);
    if (it == h->second.begin()) continue;
    --it;
    in->values_[name] = it->second;
    in->utimes_[name] = it->first;
  }
}

bool TickSync::hasPending(int64_t utime, const std::string& name) const {
  auto it = pending_.find(utime);
  return it != pending_.end() && it->second.count(name) > 0;
}

void TickSync::fire(int64_t utime, std::map<std::string, std::any>&& req) {
  Inputs in;
  for (const auto& kv : req) in.utimes_[kv.first] = utime;
  in.values_ = std::move(req);  // no copy of the messages (a camera image is a megabyte)
  addOptional(&in, utime);
  last_fired_ = utime;
  ++fired_;
  fire_(utime, in);
}

void TickSync::pushAny(const std::string& name, int64_t utime, std::any msg) {
  const bool is_req = required_set_.count(name) > 0;
  const bool is_opt = optional_set_.count(name) > 0;
  if (!is_req && !is_opt) {
    ++unknown_;
    return;
  }
  if (is_opt) {
    auto& h = history_[name];
    if (is_req)
      h[utime] = msg;
    else
      h[utime] = std::move(msg);
    while (h.size() > kHistory) h.erase(h.begin());
    if (!is_req) return;
  }
  if (mode_ == Mode::Latest) {
    latest_[name] = {utime, std::move(msg)};
    if (name != trigger_) return;
    Inputs in;
    for (const auto& r : required_) {
      auto it = latest_.find(r);
      if (it == latest_.end()) {
        ++dropped_;  // a required input never seen yet
        return;
      }
      in.values_[r] = it->second.second;
      in.utimes_[r] = it->second.first;
    }
    addOptional(&in, utime);
    last_fired_ = utime;
    ++fired_;
    fire_(utime, in);
    return;
  }
  // Exact mode.
  if (utime <= last_fired_) {
    ++late_;
    return;
  }
  auto& slot = pending_[utime];
  slot[name] = std::move(msg);
  if (slot.size() < required_set_.size()) {
    while (pending_.size() > kMaxPending) {
      pending_.erase(pending_.begin());
      ++dropped_;
    }
    return;
  }
  std::map<std::string, std::any> req = std::move(slot);
  // Drop this tick and every older incomplete one.
  auto end = pending_.upper_bound(utime);
  for (auto it = pending_.begin(); it != end;) {
    if (it->first != utime) ++dropped_;
    it = pending_.erase(it);
  }
  fire(utime, std::move(req));
}

}  // namespace ms
