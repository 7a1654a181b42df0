#include "cpu_usage.h"

#include <unistd.h>

#include "ms/proc_stat.h"

namespace ms::tools {

ProcCpu readProcCpu(pid_t pid) {
  ProcCpu c;
  const auto v = ms::procStatFields(pid, 14, 17);  // utime, stime, cutime, cstime
  if (v.empty()) return c;
  const long hz = sysconf(_SC_CLK_TCK);
  const double tick = 1.0 / static_cast<double>(hz > 0 ? hz : 100);
  c.self_s = static_cast<double>(v[0] + v[1]) * tick;
  c.children_s = static_cast<double>(v[2] + v[3]) * tick;
  c.ok = true;
  return c;
}

double cpuSeconds(const struct rusage& ru) {
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double cpuSecondsOf(int who) {
  struct rusage ru {};
  if (getrusage(who, &ru) != 0) return 0;
  return cpuSeconds(ru);
}

nlohmann::json RunCpu::toJson() const {
  nlohmann::json j = {{"robots_s", robots},     {"simulator_s", simulator},
                      {"launcher_s", launcher}, {"logger_s", logger},
                      {"runner_s", runner},     {"metrics_s", metrics},
                      {"report_s", report},     {"other_s", other()},
                      {"total_s", total},       {"robots_share", total > 0 ? robots / total : 0.0}};
  j["by_process_s"] = nlohmann::json::object();
  for (const auto& [k, v] : by_process) j["by_process_s"][k] = v;
  return j;
}

}  // namespace ms::tools
