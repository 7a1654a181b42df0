// The tick synchronizer of docs/DESIGN.md §4.
//
// Exact mode: fires for a utime once every required input with that utime has arrived,
// whatever the arrival order. Optional inputs (sensors slower than the control rate) are
// taken from a strictly earlier utime, so arrival order cannot change a run. When a tick
// fires, incomplete ticks older than it are dropped and counted.
// Latest mode: fires when the trigger input arrives, with the latest of the others
// (hardware / real-time).
//
// Messages are held in per-input pools of reused objects (issue 15.2): a message handed
// over with give() is swapped into a pooled object (the caller gets that object's old
// storage back, with its capacity, to decode the next message into), a tick's Inputs and
// an optional input's history share one object instead of copying it, and a fired tick
// returns its objects to the pool. After the first ticks nothing is allocated or copied.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

namespace ms {

namespace detail {

class MsgPool;

/// One pooled message object (reference counted; single thread).
struct MsgBox {
  virtual ~MsgBox() = default;
  int refs = 0;
  MsgPool* pool = nullptr;
  const std::type_info* type = nullptr;
};
template <class T>
struct MsgBoxT final : MsgBox {
  T value{};
};

/// The objects of one input and one message type. Owns every object; free ones keep their
/// last contents (and capacity) for the next message.
class MsgPool {
 public:
  explicit MsgPool(const std::type_info* type) : type_(type) {}
  const std::type_info& type() const { return *type_; }
  template <class T>
  MsgBoxT<T>* take() {
    if (!free_.empty()) {
      auto* b = static_cast<MsgBoxT<T>*>(free_.back());
      free_.pop_back();
      return b;
    }
    auto b = std::make_unique<MsgBoxT<T>>();
    b->pool = this;
    b->type = type_;
    MsgBoxT<T>* raw = b.get();
    all_.push_back(std::move(b));
    free_.reserve(all_.size());  // give() never allocates
    return raw;
  }
  void give(MsgBox* b) { free_.push_back(b); }
  std::size_t objects() const { return all_.size(); }

 private:
  const std::type_info* type_;
  std::vector<std::unique_ptr<MsgBox>> all_;
  std::vector<MsgBox*> free_;
};

/// A shared, read-only reference to a pooled message; empty = absent.
class MsgRef {
 public:
  MsgRef() = default;
  explicit MsgRef(MsgBox* b) : b_(b) {
    if (b_) ++b_->refs;
  }
  MsgRef(const MsgRef& o) : b_(o.b_) {
    if (b_) ++b_->refs;
  }
  MsgRef(MsgRef&& o) noexcept : b_(o.b_) { o.b_ = nullptr; }
  MsgRef& operator=(const MsgRef& o) {
    MsgRef tmp(o);
    std::swap(b_, tmp.b_);
    return *this;
  }
  MsgRef& operator=(MsgRef&& o) noexcept {
    std::swap(b_, o.b_);
    o.reset();
    return *this;
  }
  ~MsgRef() { reset(); }
  void reset() {
    if (b_ && --b_->refs == 0) b_->pool->give(b_);
    b_ = nullptr;
  }
  explicit operator bool() const { return b_ != nullptr; }
  template <class T>
  const T* get() const {
    if (!b_ || *b_->type != typeid(T)) return nullptr;
    return &static_cast<const MsgBoxT<T>*>(b_)->value;
  }

 private:
  MsgBox* b_ = nullptr;
};

}  // namespace detail

class TickSync {
 public:
  enum class Mode { Exact, Latest };

  /// What a tick fired with. Valid during the fire callback (the messages are the
  /// synchronizer's pooled objects; a copy of an Inputs must not outlive its TickSync).
  class Inputs {
   public:
    /// The input's message for this tick, or nullptr when absent (optional inputs, a
    /// rejected required input) or of another type.
    template <class T>
    const T* get(const std::string& name) const {
      const int i = index(name);
      return i < 0 ? nullptr : values_[static_cast<std::size_t>(i)].template get<T>();
    }
    /// The utime of the value handed out for `name` (-1 when the tick has no entry for it).
    int64_t utimeOf(const std::string& name) const {
      const int i = index(name);
      return i < 0 ? -1 : utimes_[static_cast<std::size_t>(i)];
    }

   private:
    friend class TickSync;
    int index(const std::string& name) const;
    void resize(const std::vector<std::string>* names);
    void clear();
    void set(std::size_t i, detail::MsgRef v, int64_t utime) {
      values_[i] = std::move(v);
      utimes_[i] = utime;
      have_[i] = 1;
    }
    const std::vector<std::string>* names_ = nullptr;
    std::vector<detail::MsgRef> values_;
    std::vector<int64_t> utimes_;
    std::vector<char> have_;
  };
  using FireFn = std::function<void(int64_t utime, const Inputs& in)>;

  /// `required`: inputs needed at every tick; `trigger` (latest mode) must be one of them.
  TickSync(Mode mode, std::vector<std::string> required, std::vector<std::string> optional,
           FireFn fire, std::string trigger = "");
  ~TickSync();
  TickSync(const TickSync&) = delete;
  TickSync& operator=(const TickSync&) = delete;

  /// Feeds one input message stamped `utime` (copied, or moved from an rvalue, into a
  /// pooled object).
  template <class T>
  void push(const std::string& name, int64_t utime, T&& msg) {
    using U = std::decay_t<T>;
    const int i = accept(name, utime);
    if (i < 0) return;
    auto* b = pool<U>(i)->template take<U>();
    b->value = std::forward<T>(msg);
    store(i, utime, detail::MsgRef(b));
  }
  /// Feeds one input message by swapping it into a pooled object: no copy, and `*msg` gets
  /// a previously used object's storage back (contents unspecified, capacity kept), so a
  /// caller that decodes into `*msg` again allocates nothing in steady state.
  template <class T>
  void give(const std::string& name, int64_t utime, T* msg) {
    const int i = accept(name, utime);
    if (i < 0) return;
    auto* b = pool<T>(i)->template take<T>();
    using std::swap;
    swap(b->value, *msg);
    store(i, utime, detail::MsgRef(b));
  }
  /// Feeds an absent input (a rejected required message) for `utime`.
  void pushAbsent(const std::string& name, int64_t utime) {
    const int i = accept(name, utime);
    if (i >= 0) store(i, utime, detail::MsgRef());
  }

  /// True when `name` has been pushed for the pending tick `utime`.
  bool hasPending(int64_t utime, const std::string& name) const;
  int64_t lastFired() const { return last_fired_; }

  Mode mode() const { return mode_; }
  long fired() const { return fired_; }
  long dropped() const { return dropped_; }  // incomplete ticks given up
  long late() const { return late_; }        // inputs for a tick already fired or dropped
  long unknown() const { return unknown_; }  // inputs with a name not declared
  std::size_t pending() const { return pending_.size(); }
  /// Message objects the pools hold (all inputs): bounded in steady state.
  std::size_t pooledObjects() const;

  static constexpr std::size_t kMaxPending = 64;
  static constexpr std::size_t kHistory = 16;

 private:
  struct Pending {
    int64_t utime = 0;
    std::vector<detail::MsgRef> vals;
    std::vector<char> have;
    std::size_t count = 0;
  };
  using History = std::vector<std::pair<int64_t, detail::MsgRef>>;

  int indexOf(const std::string& name) const;
  /// The input's index when a message for it would be kept, else -1 (counted unknown/late).
  int accept(const std::string& name, int64_t utime);
  void store(int i, int64_t utime, detail::MsgRef ref);
  template <class T>
  detail::MsgPool* pool(int i) {
    auto& list = pools_[static_cast<std::size_t>(i)];
    for (auto& p : list)
      if (p->type() == typeid(T)) return p.get();
    list.push_back(std::make_unique<detail::MsgPool>(&typeid(T)));
    return list.back().get();
  }
  Inputs* acquireInputs();
  void releaseInputs();
  void fireWith(int64_t utime, Inputs* in);
  void addOptional(Inputs* in, int64_t before) const;
  Pending* pendingSlot(int64_t utime);
  void release(Pending* p);

  Mode mode_;
  std::vector<std::string> required_;
  std::vector<std::string> names_;  // every declared input once: required, then optional
  std::vector<char> is_req_, is_opt_;
  std::vector<int> opt_order_;  // optional inputs in name order (as the old std::set)
  std::size_t n_required_ = 0;  // distinct required inputs
  std::map<std::string, int> index_;
  FireFn fire_;
  std::string trigger_;
  // The pools first: everything below holds references into them.
  std::vector<std::vector<std::unique_ptr<detail::MsgPool>>> pools_;
  std::vector<std::unique_ptr<Pending>> pending_store_;
  std::vector<Pending*> pending_;  // exact mode, sorted by utime
  std::vector<Pending*> pending_free_;
  std::vector<History> history_;                            // optional inputs, sorted by utime
  std::vector<std::pair<int64_t, detail::MsgRef>> latest_;  // latest mode
  std::vector<char> have_latest_;
  std::vector<std::unique_ptr<Inputs>> inputs_;  // one per nesting depth of fire callbacks
  std::size_t depth_ = 0;
  int64_t last_fired_ = INT64_MIN;
  long fired_ = 0, dropped_ = 0, late_ = 0, unknown_ = 0;
};

}  // namespace ms
