#include "ms/log.h"

#include <cstdio>
#include <string>

namespace ms {
namespace {
std::string g_name = "motionstack";

void vlog(const char* level, const char* fmt, va_list ap) {
  char buf[2048];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  std::fprintf(stderr, "[%s] %s%s\n", g_name.c_str(), level, buf);
}
}  // namespace

void setLogName(const std::string& name) {
  g_name = name;
}

void logInfo(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog("", fmt, ap);
  va_end(ap);
}
void logWarn(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog("warning: ", fmt, ap);
  va_end(ap);
}
void logError(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog("error: ", fmt, ap);
  va_end(ap);
}

bool RateLimiter::allow(const std::string& key, long* suppressed) {
  const auto now = std::chrono::steady_clock::now();
  Entry& e = entries_[key];
  if (!e.seen || std::chrono::duration<double>(now - e.last).count() >= period_) {
    if (suppressed) *suppressed = e.held;
    e.seen = true;
    e.last = now;
    e.held = 0;
    return true;
  }
  ++e.held;
  return false;
}

}  // namespace ms
