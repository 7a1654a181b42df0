#include "module_watch.h"

#include <fstream>
#include <sstream>

namespace ms::tools {

ModuleWatch::ModuleWatch(Options opt,
                         std::map<std::string, std::map<std::string, std::string>> stacks)
    : opt_(std::move(opt)), stacks_(std::move(stacks)) {}

pid_t ModuleWatch::parentOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(in, s);
  const auto close = s.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return -1;
  std::istringstream rest(s.substr(close + 1));
  char state;
  long ppid = -1;
  rest >> state >> ppid;
  return static_cast<pid_t>(ppid);
}

bool ModuleWatch::allowed(const std::string& name, const std::string& exe) const {
  return opt_.allowed.count(name) || (!exe.empty() && opt_.allowed.count(exe)) ||
         opt_.allowed.count("*");
}

std::string ModuleWatch::onProcman(const motionstack::procman_status_t& m) {
  for (const auto& p : m.procs) {
    std::string robot;
    if (p.state == "running" && p.pid > 0) {
      auto it = launchers_.find(ppid_(p.pid));
      if (it != launchers_.end()) pid_robot_[p.pid] = it->second;
    }
    if (auto it = pid_robot_.find(p.pid); it != pid_robot_.end()) robot = it->second;
    if (robot.empty() && stacks_.size() == 1) robot = stacks_.begin()->first;
    std::string exe;
    if (auto s = stacks_.find(robot); s != stacks_.end())
      if (auto e = s->second.find(p.name); e != s->second.end()) exe = e->second;
    const std::string who = p.name + (robot.empty() ? "" : " (" + robot + ")");
    const std::string key = m.launch + "/" + p.name + "/" + robot;
    const bool ended = p.state == "failed" || p.state == "exited" || p.state == "backoff";
    int& seen = restarts_[key];
    const bool restarted = p.restarts > seen;
    if (!ended && !restarted) continue;
    if (!allowed(p.name, exe)) {
      std::string why = "module " + who + " died (exit code " + std::to_string(p.exit_code) +
                        ", state " + p.state +
                        (p.restarts ? ", " + std::to_string(p.restarts) + " restarts" : "") +
                        "); allow it with --allow-exit " + p.name;
      return why;
    }
    if (restarted) {
      seen = p.restarts;
      notes_.push_back("module " + who + " restarted (allowed, restart " +
                       std::to_string(p.restarts) + ")");
      // Re-send the task once the new process reports (then it is subscribed).
      for (const auto& [r, procs] : stacks_) {
        if (!robot.empty() && r != robot) continue;
        auto e = procs.find(p.name);
        if (e != procs.end()) pending_[r].insert(e->second);
      }
    } else if (!reported_.count(key)) {
      reported_.insert(key);
      notes_.push_back("module " + who + " ended (allowed, code " + std::to_string(p.exit_code) +
                       ")");
    }
  }
  return "";
}

bool ModuleWatch::onNodeStatus(const std::string& robot, const std::string& node, double now_s) {
  last_seen_[{robot, node}] = now_s;
  auto it = pending_.find(robot);
  if (it == pending_.end() || !it->second.erase(node)) return false;
  notes_.push_back("TASK of " + robot + " re-published for the restarted " + node);
  return true;
}

void ModuleWatch::onWarning(const std::string& robot, const std::string& node,
                            const std::string& warning) {
  if (warning.empty()) return;
  auto& w = warnings_[{robot, node}];
  if (w.first.empty()) w.first = warning;
  ++w.second;
}

std::vector<std::string> ModuleWatch::notes() const {
  std::vector<std::string> out = notes_;
  for (const auto& [key, w] : warnings_)
    out.push_back("module " + key.second + " (" + key.first + ") warned in " +
                  std::to_string(w.second) + " NODE_STATUS: " + w.first);
  return out;
}

std::string ModuleWatch::checkSilence(double now_s) const {
  if (opt_.silent_s <= 0) return "";
  for (const auto& [key, t] : last_seen_) {
    if (now_s - t <= opt_.silent_s) continue;
    std::string name;  // the process name, for --allow-exit
    if (auto s = stacks_.find(key.first); s != stacks_.end())
      for (const auto& [n, e] : s->second)
        if (e == key.second) name = n;
    if (allowed(name, key.second)) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f", now_s - t);
    return "module " + key.second + " (" + key.first + ") silent for " + buf +
           " s: no NODE_STATUS (stopped or hung?)";
  }
  return "";
}

std::string ModuleWatch::onSimStatus(int missed) {
  consecutive_ = missed > last_missed_ ? consecutive_ + 1 : 0;
  last_missed_ = missed;
  if (opt_.max_missed > 0 && consecutive_ >= opt_.max_missed)
    return std::to_string(consecutive_) +
           " consecutive ticks with a missed deadline (--max-missed " +
           std::to_string(opt_.max_missed) + "): a module does not answer";
  return "";
}

}  // namespace ms::tools
