#include "ms/tick_sync.h"

#include <algorithm>
#include <set>

namespace ms {

int TickSync::Inputs::index(const std::string& name) const {
  if (!names_) return -1;
  for (std::size_t i = 0; i < names_->size(); ++i)
    if (have_[i] && (*names_)[i] == name) return static_cast<int>(i);
  return -1;
}

void TickSync::Inputs::resize(const std::vector<std::string>* names) {
  names_ = names;
  values_.resize(names->size());
  utimes_.assign(names->size(), -1);
  have_.assign(names->size(), 0);
}

void TickSync::Inputs::clear() {
  for (std::size_t i = 0; i < values_.size(); ++i) {
    values_[i].reset();
    utimes_[i] = -1;
    have_[i] = 0;
  }
}

TickSync::TickSync(Mode mode, std::vector<std::string> required, std::vector<std::string> optional,
                   FireFn fire, std::string trigger)
    : mode_(mode),
      required_(std::move(required)),
      fire_(std::move(fire)),
      trigger_(std::move(trigger)) {
  if (mode_ == Mode::Latest && trigger_.empty() && !required_.empty()) trigger_ = required_[0];
  auto add = [this](const std::string& n) {
    auto it = index_.find(n);
    if (it != index_.end()) return it->second;
    const int i = static_cast<int>(names_.size());
    names_.push_back(n);
    is_req_.push_back(0);
    is_opt_.push_back(0);
    index_[n] = i;
    return i;
  };
  for (const auto& r : required_) {
    const int i = add(r);
    if (!is_req_[static_cast<std::size_t>(i)]) ++n_required_;
    is_req_[static_cast<std::size_t>(i)] = 1;
  }
  const std::set<std::string> opt_sorted(optional.begin(), optional.end());
  for (const auto& o : opt_sorted) {
    const int i = add(o);
    is_opt_[static_cast<std::size_t>(i)] = 1;
    opt_order_.push_back(i);
  }
  const std::size_t n = names_.size();
  pools_.resize(n);
  history_.resize(n);
  for (auto& h : history_) h.reserve(kHistory + 1);
  latest_.resize(n, {0, detail::MsgRef()});
  have_latest_.assign(n, 0);
  pending_.reserve(kMaxPending + 2);
  pending_free_.reserve(kMaxPending + 2);
  inputs_.push_back(std::make_unique<Inputs>());
  inputs_.back()->resize(&names_);
}

TickSync::~TickSync() {
  // Every reference back into the pools goes before the pools themselves.
  inputs_.clear();
  pending_.clear();
  pending_free_.clear();
  pending_store_.clear();
  history_.clear();
  latest_.clear();
}

std::size_t TickSync::pooledObjects() const {
  std::size_t n = 0;
  for (const auto& list : pools_)
    for (const auto& p : list) n += p->objects();
  return n;
}

int TickSync::indexOf(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

int TickSync::accept(const std::string& name, int64_t utime) {
  const int i = indexOf(name);
  if (i < 0) {
    ++unknown_;
    return -1;
  }
  // A required-only input for a tick already fired or dropped is not kept (counted late).
  if (mode_ == Mode::Exact && !is_opt_[static_cast<std::size_t>(i)] && utime <= last_fired_) {
    ++late_;
    return -1;
  }
  return i;
}

TickSync::Inputs* TickSync::acquireInputs() {
  // A fire callback that feeds this synchronizer again gets its own Inputs.
  if (depth_ == inputs_.size()) {
    inputs_.push_back(std::make_unique<Inputs>());
    inputs_.back()->resize(&names_);
  }
  return inputs_[depth_++].get();
}

void TickSync::releaseInputs() {
  inputs_[--depth_]->clear();
}

void TickSync::addOptional(Inputs* in, int64_t before) const {
  for (int oi : opt_order_) {
    const auto i = static_cast<std::size_t>(oi);
    const History& h = history_[i];
    if (h.empty()) continue;
    // Exact mode: strictly earlier utime. Latest mode: anything up to now.
    auto cmp = [](const std::pair<int64_t, detail::MsgRef>& e, int64_t u) { return e.first < u; };
    auto it = mode_ == Mode::Exact
                  ? std::lower_bound(h.begin(), h.end(), before, cmp)
                  : std::upper_bound(h.begin(), h.end(), before,
                                     [](int64_t u, const std::pair<int64_t, detail::MsgRef>& e) {
                                       return u < e.first;
                                     });
    if (it == h.begin()) continue;
    --it;
    in->set(i, it->second, it->first);
  }
}

void TickSync::fireWith(int64_t utime, Inputs* in) {
  addOptional(in, utime);
  last_fired_ = utime;
  ++fired_;
  fire_(utime, *in);
}

bool TickSync::hasPending(int64_t utime, const std::string& name) const {
  const int i = indexOf(name);
  if (i < 0) return false;
  for (const Pending* p : pending_)
    if (p->utime == utime) return p->have[static_cast<std::size_t>(i)] != 0;
  return false;
}

TickSync::Pending* TickSync::pendingSlot(int64_t utime) {
  auto it = std::lower_bound(pending_.begin(), pending_.end(), utime,
                             [](const Pending* p, int64_t u) { return p->utime < u; });
  if (it != pending_.end() && (*it)->utime == utime) return *it;
  Pending* p = nullptr;
  if (!pending_free_.empty()) {
    p = pending_free_.back();
    pending_free_.pop_back();
  } else {
    pending_store_.push_back(std::make_unique<Pending>());
    p = pending_store_.back().get();
    p->vals.resize(names_.size());
    p->have.assign(names_.size(), 0);
    pending_free_.reserve(pending_store_.size());
  }
  p->utime = utime;
  p->count = 0;
  pending_.insert(it, p);
  return p;
}

void TickSync::release(Pending* p) {
  for (std::size_t i = 0; i < p->vals.size(); ++i) {
    p->vals[i].reset();
    p->have[i] = 0;
  }
  p->count = 0;
  pending_free_.push_back(p);
}

void TickSync::store(int ii, int64_t utime, detail::MsgRef ref) {
  const auto i = static_cast<std::size_t>(ii);
  if (is_opt_[i]) {
    History& h = history_[i];
    auto it = std::lower_bound(
        h.begin(), h.end(), utime,
        [](const std::pair<int64_t, detail::MsgRef>& e, int64_t u) { return e.first < u; });
    if (it != h.end() && it->first == utime)
      it->second = ref;
    else
      h.insert(it, {utime, ref});
    while (h.size() > kHistory) h.erase(h.begin());
    if (!is_req_[i]) return;
  }
  if (mode_ == Mode::Latest) {
    latest_[i] = {utime, std::move(ref)};
    have_latest_[i] = 1;
    if (names_[i] != trigger_) return;
    Inputs* in = acquireInputs();
    for (const auto& r : required_) {
      const auto j = static_cast<std::size_t>(indexOf(r));
      if (!have_latest_[j]) {
        ++dropped_;  // a required input never seen yet
        releaseInputs();
        return;
      }
      in->set(j, latest_[j].second, latest_[j].first);
    }
    fireWith(utime, in);
    releaseInputs();
    return;
  }
  // Exact mode.
  if (utime <= last_fired_) {
    ++late_;
    return;
  }
  Pending* slot = pendingSlot(utime);
  if (!slot->have[i]) {
    slot->have[i] = 1;
    ++slot->count;
  }
  slot->vals[i] = std::move(ref);
  if (slot->count < n_required_) {
    while (pending_.size() > kMaxPending) {
      release(pending_.front());
      pending_.erase(pending_.begin());
      ++dropped_;
    }
    return;
  }
  Inputs* in = acquireInputs();
  for (std::size_t j = 0; j < names_.size(); ++j)
    if (slot->have[j]) in->set(j, std::move(slot->vals[j]), utime);  // no copy of the messages
  // Drop this tick and every older incomplete one.
  std::size_t k = 0;
  while (k < pending_.size() && pending_[k]->utime <= utime) {
    if (pending_[k]->utime != utime) ++dropped_;
    release(pending_[k]);
    ++k;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(k));
  fireWith(utime, in);
  releaseInputs();
}

}  // namespace ms
