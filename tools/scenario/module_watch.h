// What ms-scenario watches while a run goes on, free of LCM so it can be tested:
//  - every module of every stack, through ms-launch's PROCMAN_STATUS: a process that died
//    (failed, exited, in back-off or restarted) fails the run unless it is allowed
//    (--allow-exit NAME); an allowed module that was restarted gets the robot's current
//    TASK again as soon as its NODE_STATUS shows it is back (it would idle otherwise);
//  - every module's NODE_STATUS: one silent for silent_s (SIGSTOP, a hang) fails the run;
//  - SIM_STATUS.missed_deadlines: max_missed consecutive ticks with a missed deadline end
//    a hopeless run (a dead or stopped arbiter costs a whole deadline per tick).
#pragma once

#include <sys/types.h>

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "motionstack/procman_status_t.hpp"

namespace ms::tools {

class ModuleWatch {
 public:
  struct Options {
    std::set<std::string> allowed;  // process names (or executables) allowed to die
    double silent_s = 10.0;         // NODE_STATUS silence that fails the run (<= 0: off)
    int max_missed = 5;             // consecutive missed-deadline ticks (<= 0: off)
  };
  /// stacks: robot -> (process name -> executable base name, e.g. posture -> ms-posture).
  ModuleWatch(Options opt, std::map<std::string, std::map<std::string, std::string>> stacks);

  /// The ms-launch process of `robot` (its children's parent pid names the robot).
  void setLauncher(pid_t pid, const std::string& robot) { launchers_[pid] = robot; }
  /// Parent pid lookup (default: /proc/PID/stat); tests replace it.
  void setParentLookup(std::function<pid_t(pid_t)> f) { ppid_ = std::move(f); }

  /// Returns a failure reason ("" = fine).
  std::string onProcman(const motionstack::procman_status_t& m);
  /// A NODE_STATUS of `node` on `robot` at time now_s; true when the robot's TASK must be
  /// re-published now (the node was restarted and is listening again).
  bool onNodeStatus(const std::string& robot, const std::string& node, double now_s);
  /// A NODE_STATUS warning (NODE_STATUS.warning, non-empty): the first one of each module is
  /// kept as a note, later ones are counted (a utime mismatch, a second ACTUATION publisher).
  void onWarning(const std::string& robot, const std::string& node, const std::string& warning);
  /// A NODE_STATUS silence longer than silent_s ("" = none).
  std::string checkSilence(double now_s) const;
  /// A SIM_STATUS with its cumulative missed-deadline count ("" = fine).
  std::string onSimStatus(int missed_deadlines);
  /// Things worth printing at the end (allowed restarts, re-published tasks).
  std::vector<std::string> notes() const;

  static pid_t parentOf(pid_t pid);

 private:
  bool allowed(const std::string& name, const std::string& exe) const;

  Options opt_;
  std::map<std::string, std::map<std::string, std::string>> stacks_;
  std::map<pid_t, std::string> launchers_;
  std::function<pid_t(pid_t)> ppid_ = parentOf;
  std::map<pid_t, std::string> pid_robot_;                // module pid -> robot (seen running)
  std::map<std::string, int> restarts_;                   // launch/name/robot -> restarts seen
  std::map<std::string, std::set<std::string>> pending_;  // robot -> nodes to re-send to
  std::map<std::pair<std::string, std::string>, double> last_seen_;  // (robot, node) -> s
  std::set<std::string> reported_;
  std::vector<std::string> notes_;
  // (robot, node) -> first warning and how many NODE_STATUS carried one.
  std::map<std::pair<std::string, std::string>, std::pair<std::string, long>> warnings_;
  int last_missed_ = 0;
  int consecutive_ = 0;
};

}  // namespace ms::tools
