// Integration-test harness: real executables as child processes on an isolated LCM URL.
//
// Children are always reaped: ProcessGroup's destructor stops them (SIGTERM, then SIGKILL)
// when a test ends or an assertion fails, and every child gets PR_SET_PDEATHSIG so it dies
// with the test process even if that crashes.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <deque>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ms/bus.h"

namespace ms::test {

/// Path of a built executable (build/bin/NAME; a test helper ms-test-* is in build/test-bin).
std::string bin(const std::string& name);
/// Path inside the source tree.
std::string src(const std::string& rel);
/// A fresh temporary directory for this test (removed by nobody: inspect after failure).
std::string tempDir(const std::string& tag);

class ProcessGroup {
 public:
  explicit ProcessGroup(std::string lcm_url);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;

  /// Starts `exe args...` with LCM_DEFAULT_URL set to the group's URL; output goes to
  /// `log_path` (default: a file in /tmp named after the process). Returns the pid.
  pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
              const std::string& log_path = "", const std::map<std::string, std::string>& env = {});
  /// True while the process runs (reaps it if it exited).
  bool alive(pid_t pid);
  /// Waits for exit up to timeout_s; returns the exit code (128+signal), or nullopt.
  std::optional<int> wait(pid_t pid, double timeout_s);
  /// SIGTERM, grace, then SIGKILL; returns the exit code.
  int stop(pid_t pid, double grace_s = 3.0);
  void stopAll();
  const std::string& url() const { return url_; }
  std::string logOf(pid_t pid) const;

 private:
  std::string url_;
  std::map<pid_t, std::string> logs_;
  std::map<pid_t, int> exited_;
};

/// Raises a subscription's queue to 100000 messages: LCM's default of 30 drops messages
/// silently whenever the test process lags (a lock-step sim outruns it easily).
inline lcm::Subscription* bigQueue(lcm::Subscription* s) {
  if (s) s->setQueueCapacity(100000);
  return s;
}

/// Reads a whole text file ("" if missing).
std::string readFile(const std::string& path);

/// Whether this process may use SCHED_FIFO (root alone is not enough in a container without
/// CAP_SYS_NICE): tried on the calling thread and undone.
bool canUseSchedFifo();

/// Subscribes in the test process and waits for messages with a timeout.
class Listener {
 public:
  explicit Listener(const std::string& url);
  ~Listener();
  /// The bus on the URL (channels placed as every module places them: ms/bus.h).
  ms::Bus& lcm() { return lcm_; }

  /// Starts buffering `channel` now. Afterwards waitFor()/collect() on it also see the
  /// messages that arrived before they were called (each message is handed out once), so
  /// there is no race between publishing a request and waiting for the reply. Without
  /// listen(), waitFor() only sees messages arriving after it subscribed.
  void listen(const std::string& channel);

  /// Waits until `pred(msg)` holds for a decoded message on `channel`, up to timeout_s.
  template <class T>
  std::optional<T> waitFor(const std::string& channel, double timeout_s,
                           std::function<bool(const T&)> pred = nullptr);
  /// Collects every message of type T on `channel` during `duration_s`.
  template <class T>
  std::vector<T> collect(const std::string& channel, double duration_s);

 private:
  template <class T>
  static bool decodeRaw(const std::vector<uint8_t>& raw, T* out) {
    try {
      return out->decode(raw.data(), 0, static_cast<int>(raw.size())) >= 0;
    } catch (...) {
      return false;
    }
  }

  ms::Bus lcm_;
  std::map<std::string, std::deque<std::vector<uint8_t>>> buffered_;
  std::vector<lcm::Subscription*> listen_subs_;
};

template <class T>
std::optional<T> Listener::waitFor(const std::string& channel, double timeout_s,
                                   std::function<bool(const T&)> pred) {
  std::optional<T> got;
  auto buf = buffered_.find(channel);
  if (buf != buffered_.end()) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      while (!buf->second.empty()) {
        std::vector<uint8_t> raw = std::move(buf->second.front());
        buf->second.pop_front();
        T m;
        if (decodeRaw(raw, &m) && (!pred || pred(m))) return m;
      }
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      lcm_.handleTimeout(20);
    }
  }
  struct Ctx {
    std::optional<T>* got;
    std::function<bool(const T&)>* pred;
  } ctx{&got, &pred};
  auto* s = lcm_.subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rb, const std::string&, Ctx* c) {
        if (*c->got) return;
        T m;
        try {
          if (m.decode(rb->data, 0, rb->data_size) < 0) return;
        } catch (...) {
          return;
        }
        if (!*c->pred || (*c->pred)(m)) *c->got = m;
      },
      &ctx);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  if (s) s->setQueueCapacity(10000);
  while (!got && std::chrono::steady_clock::now() < end) lcm_.handleTimeout(20);
  lcm_.unsubscribe(s);
  return got;
}

template <class T>
std::vector<T> Listener::collect(const std::string& channel, double duration_s) {
  std::vector<T> out;
  auto buf = buffered_.find(channel);
  if (buf != buffered_.end()) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    while (std::chrono::steady_clock::now() < end) lcm_.handleTimeout(20);
    for (const auto& raw : buf->second) {
      T m;
      if (decodeRaw(raw, &m)) out.push_back(m);
    }
    buf->second.clear();
    return out;
  }
  auto* s = lcm_.subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rb, const std::string&, std::vector<T>* o) {
        T m;
        try {
          if (m.decode(rb->data, 0, rb->data_size) < 0) return;
        } catch (...) {
          return;
        }
        o->push_back(m);
      },
      &out);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  if (s) s->setQueueCapacity(10000);
  while (std::chrono::steady_clock::now() < end) lcm_.handleTimeout(20);
  lcm_.unsubscribe(s);
  return out;
}

}  // namespace ms::test
