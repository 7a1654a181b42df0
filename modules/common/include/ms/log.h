// Minimal logging: one line per message to stderr, with a rate limiter for messages
// that a bad input stream could repeat thousands of times.
#pragma once

#include <chrono>
#include <cstdarg>
#include <map>
#include <string>

namespace ms {

void setLogName(const std::string& name);
void logInfo(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void logWarn(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void logError(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// Allows a message with a given key at most once per period (wall clock: diagnostics
/// only, never control). Counts what it suppresses.
class RateLimiter {
 public:
  explicit RateLimiter(double period_s = 1.0) : period_(period_s) {}
  /// True when the message may be printed now; *suppressed gets how many were held back.
  bool allow(const std::string& key, long* suppressed = nullptr);

 private:
  struct Entry {
    std::chrono::steady_clock::time_point last{};
    long held = 0;
    bool seen = false;
  };
  double period_;
  std::map<std::string, Entry> entries_;
};

}  // namespace ms
