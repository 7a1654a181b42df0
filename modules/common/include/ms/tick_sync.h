// The tick synchronizer of docs/DESIGN.md §4.
//
// Exact mode: fires for a utime once every required input with that utime has arrived,
// whatever the arrival order. Optional inputs (sensors slower than the control rate) are
// taken from a strictly earlier utime, so arrival order cannot change a run. When a tick
// fires, incomplete ticks older than it are dropped and counted.
// Latest mode: fires when the trigger input arrives, with the latest of the others
// (hardware / real-time).
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace ms {

class TickSync {
 public:
  enum class Mode { Exact, Latest };

  class Inputs {
   public:
    /// The input's message for this tick, or nullptr when absent (optional inputs).
    template <class T>
    const T* get(const std::string& name) const {
      auto it = values_.find(name);
      if (it == values_.end()) return nullptr;
      return std::any_cast<T>(&it->second);
    }
    /// The utime of the value handed out for `name` (-1 when absent).
    int64_t utimeOf(const std::string& name) const {
      auto it = utimes_.find(name);
      return it == utimes_.end() ? -1 : it->second;
    }

   private:
    friend class TickSync;
    std::map<std::string, std::any> values_;
    std::map<std::string, int64_t> utimes_;
  };
  using FireFn = std::function<void(int64_t utime, const Inputs& in)>;

  /// `required`: inputs needed at every tick; `trigger` (latest mode) must be one of them.
  TickSync(Mode mode, std::vector<std::string> required, std::vector<std::string> optional,
           FireFn fire, std::string trigger = "");

  /// Feeds one input message stamped `utime`.
  template <class T>
  void push(const std::string& name, int64_t utime, const T& msg) {
    pushAny(name, utime, std::any(msg));
  }
  void pushAny(const std::string& name, int64_t utime, std::any msg);

  /// True when `name` has been pushed for the pending tick `utime`.
  bool hasPending(int64_t utime, const std::string& name) const;
  int64_t lastFired() const { return last_fired_; }

  Mode mode() const { return mode_; }
  long fired() const { return fired_; }
  long dropped() const { return dropped_; }  // incomplete ticks given up
  long late() const { return late_; }        // inputs for a tick already fired or dropped
  long unknown() const { return unknown_; }  // inputs with a name not declared
  std::size_t pending() const { return pending_.size(); }

  static constexpr std::size_t kMaxPending = 64;
  static constexpr std::size_t kHistory = 16;

 private:
  void fire(int64_t utime, std::map<std::string, std::any>&& req);
  void addOptional(Inputs* in, int64_t before) const;

  Mode mode_;
  std::vector<std::string> required_;
  std::set<std::string> required_set_, optional_set_;
  FireFn fire_;
  std::string trigger_;
  std::map<int64_t, std::map<std::string, std::any>> pending_;  // exact mode
  std::map<std::string, std::map<int64_t, std::any>> history_;  // optional inputs
  std::map<std::string, std::pair<int64_t, std::any>> latest_;  // latest mode
  int64_t last_fired_ = INT64_MIN;
  long fired_ = 0, dropped_ = 0, late_ = 0, unknown_ = 0;
};

}  // namespace ms
