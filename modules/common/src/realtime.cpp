#include "ms/realtime.h"

#include <malloc.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "ms/cli.h"

namespace ms {

bool setRealtimePriority(pid_t pid, int priority) {
  sched_param sp{};
  sp.sched_priority = priority > 0 ? priority : 0;
  return sched_setscheduler(pid, (priority > 0 ? SCHED_FIFO : SCHED_OTHER) | SCHED_RESET_ON_FORK,
                            &sp) == 0;
}

bool realtimePrioritiesEnabled() {
  return envSwitchOn("MS_LAUNCH_RT");
}

bool parseCpuList(const std::string& text, std::vector<int>* cpus, std::string* err) {
  auto fail = [&](const std::string& why) {
    if (err) *err = "bad CPU list '" + text + "': " + why + " (e.g. 0, 0,2 or 1-3)";
    return false;
  };
  auto number = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos)
      return false;
    *v = std::atoi(s.c_str());
    return *v < CPU_SETSIZE;
  };
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  if (text.empty()) return fail("empty");
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    int a = 0, b = 0;
    if (dash == std::string::npos) {
      if (!number(item, &a)) return fail("'" + item + "' is not a CPU number");
      b = a;
    } else if (!number(item.substr(0, dash), &a) || !number(item.substr(dash + 1), &b) || b < a) {
      return fail("'" + item + "' is not a range FIRST-LAST");
    }
    for (int c = a; c <= b; ++c) out.push_back(c);
  }
  if (out.empty() || text.back() == ',') return fail("empty item");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  *cpus = out;
  return true;
}

std::string formatCpuList(const std::vector<int>& cpus) {
  std::string s;
  for (size_t i = 0; i < cpus.size();) {
    size_t j = i;
    while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(cpus[i]);
    if (j > i) s += "-" + std::to_string(cpus[j]);
    i = j + 1;
  }
  return s;
}

std::vector<int> allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> out;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return out;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) out.push_back(c);
  return out;
}

bool setCpuAffinity(pid_t pid, const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) {
    if (c < 0 || c >= CPU_SETSIZE) {
      errno = EINVAL;
      return false;
    }
    CPU_SET(c, &set);
  }
  return sched_setaffinity(pid, sizeof set, &set) == 0;
}

void keepFreedMemory() {
  if (!envSwitchOn("MS_KEEP_FREED_MEMORY")) return;
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
}

}  // namespace ms
