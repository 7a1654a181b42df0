#include "ms/proc_stat.h"

#include <fstream>
#include <sstream>
#include <string>

namespace ms {

std::vector<long long> procStatFields(pid_t pid, int first, int last) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (first < 3 || last < first || !f || !std::getline(f, line)) return {};
  // Field 2 (the command) is in parentheses and may contain spaces and ')'.
  const auto rp = line.rfind(')');
  if (rp == std::string::npos || rp + 2 > line.size()) return {};
  std::istringstream in(line.substr(rp + 2));
  std::vector<long long> out;
  std::string field;
  for (int i = 3; i <= last && in >> field; ++i) {
    if (i < first) continue;
    try {
      out.push_back(std::stoll(field));
    } catch (const std::exception&) {
      return {};
    }
  }
  if (static_cast<int>(out.size()) != last - first + 1) return {};
  return out;
}

}  // namespace ms
