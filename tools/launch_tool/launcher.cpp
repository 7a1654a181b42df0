#include "launcher.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>

#include "child.h"
#include "motionstack/procman_status_t.hpp"
#include "ms/bus.h"
#include "ms/realtime.h"

namespace ms::launch {

namespace {
int g_sig_pipe[2] = {-1, -1};
volatile sig_atomic_t g_stop_signals = 0;

void onSignal(int sig) {
  const int saved = errno;
  if (sig == SIGINT || sig == SIGTERM) ++g_stop_signals;
  const char c = static_cast<char>(sig);
  if (g_sig_pipe[1] >= 0) (void)!write(g_sig_pipe[1], &c, 1);
  errno = saved;
}

std::string regexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::strchr(".^$|()[]{}*+?\\", c)) out += '\\';
    out += c;
  }
  return out;
}

double secondsUntil(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(t - std::chrono::steady_clock::now()).count();
}
}  // namespace

const char* Launcher::stateName(State s) {
  switch (s) {
    case State::Pending:
      return "pending";
    case State::Running:
      return "running";
    case State::Backoff:
      return "backoff";
    case State::Exited:
      return "exited";
    case State::Failed:
      return "failed";
    case State::Stopped:
      return "stopped";
  }
  return "?";
}

Launcher::Launcher(LaunchSpec spec, RunOptions opt) : spec_(std::move(spec)), opt_(std::move(opt)) {
  for (const auto& p : spec_.processes) {
    Proc pr;
    pr.spec = p;
    procs_.push_back(pr);
  }
}

Launcher::~Launcher() {
  for (auto& p : procs_) {
    if (p.pid > 0) signalGroup(p.pid, SIGKILL);
    if (p.log) fclose(p.log);
    if (p.out_fd >= 0) close(p.out_fd);
  }
  if (launcher_log_) fclose(launcher_log_);
}

void Launcher::say(const char* fmt, ...) {
  char buf[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  std::fprintf(stdout, "[ms-launch] %s\n", buf);
  std::fflush(stdout);
  if (launcher_log_) {
    std::fprintf(launcher_log_, "%s\n", buf);
    std::fflush(launcher_log_);
  }
}

bool Launcher::depsSatisfied(Proc& p, std::string* failed_dep) {
  for (const auto& a : p.spec.after) {
    auto it =
        std::find_if(procs_.begin(), procs_.end(), [&](const Proc& q) { return q.spec.name == a; });
    if (it == procs_.end()) continue;
    if (it->state == State::Running) continue;
    if (it->state == State::Exited && it->exit_code == 0 && it->ever_ran) continue;
    if (it->state == State::Failed || it->state == State::Stopped ||
        (it->state == State::Exited && it->exit_code != 0)) {
      *failed_dep = a;
    }
    return false;
  }
  if (!p.spec.after_channel.empty() && !p.channel_seen) return false;
  return true;
}

void Launcher::startProcess(Proc& p) {
  if (!p.log) {
    const std::string path = opt_.log_dir + "/" + p.spec.name + ".log";
    p.log = std::fopen(path.c_str(), "w");
    if (!p.log) say("warning: cannot open %s: %s", path.c_str(), std::strerror(errno));
  }
  SpawnOptions so;
  so.exe = p.spec.exe;
  so.args = p.spec.args;
  so.env = p.spec.env;
  so.env["LCM_DEFAULT_URL"] = opt_.lcm_url;
  if (p.spec.rt_priority > 0 && p.spec.rt_when_active && opt_.rt)
    so.env["MS_RT_PRIORITY_WHEN_ACTIVE"] = std::to_string(p.spec.rt_priority);
  so.cwd = p.spec.cwd;
  so.pipe_output = true;
  std::string err;
  int fd = -1;
  const pid_t pid = spawnChild(so, &fd, &err);
  if (p.log) {
    std::fprintf(p.log, "[ms-launch] %s %s (%s)\n", p.restarts ? "restart" : "start",
                 p.spec.exe.c_str(),
                 p.restarts ? ("restart " + std::to_string(p.restarts)).c_str() : "first start");
    std::fflush(p.log);
  }
  if (pid < 0) {
    say("%s: %s", p.spec.name.c_str(), err.c_str());
    p.exit_code = 127;
    // An exec failure is a failure like any other: the restart policy applies.
    onExit(p, 127 << 8);
    return;
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  if (p.out_fd >= 0) {
    readOutput(p, true);
    close(p.out_fd);
  }
  p.out_fd = fd;
  p.pid = pid;
  p.last_pid = pid;
  applyPriority(p);
  p.state = State::Running;
  p.ever_ran = true;
  p.stop_sent = false;
  p.last_cpu_s = 0;
  p.last_cpu_t = Clock::now();
  say("started %s (pid %d)%s", p.spec.name.c_str(), pid,
      p.restarts ? (", restart " + std::to_string(p.restarts)).c_str() : "");
  publishStatus();
}

// rt_priority: SCHED_FIFO for the control path (issue 15), set on the child right after the
// fork: its threads, created later, inherit it; its own children do not
// (SCHED_RESET_ON_FORK). With rt_when: active the module takes it itself while it commands
// (ms::Module, MS_RT_PRIORITY_WHEN_ACTIVE). Refused (no root / CAP_SYS_NICE / rtprio
// limit): said once, and the process runs with normal scheduling.
// --control-cpus: every process of the control path (an rt_priority, rt_when: active too)
// runs on those CPUs; refused (a CPU not online): said once, and it runs where ms-launch may.
void Launcher::applyPriority(Proc& p) {
  if (p.spec.rt_priority <= 0 || !opt_.rt) return;
  if (!opt_.control_cpus.empty() && !setCpuAffinity(p.pid, opt_.control_cpus)) {
    if (!p.cpu_warned)
      say("warning: %s: cannot run on CPUs %s (%s): the CPUs ms-launch may use",
          p.spec.name.c_str(), formatCpuList(opt_.control_cpus).c_str(), std::strerror(errno));
    p.cpu_warned = true;
  }
  if (p.spec.rt_when_active) return;
  if (setRealtimePriority(p.pid, p.spec.rt_priority)) return;
  if (!p.rt_warned)
    say("warning: %s: cannot run at rt_priority %d (SCHED_FIFO: %s; needs root, CAP_SYS_NICE "
        "or an rtprio limit): normal scheduling",
        p.spec.name.c_str(), p.spec.rt_priority, std::strerror(errno));
  p.rt_warned = true;
}

void Launcher::emitLine(Proc& p, const std::string& line) {
  if (p.log) {
    std::fprintf(p.log, "%s\n", line.c_str());
    std::fflush(p.log);
  }
  if (opt_.echo) std::fprintf(stdout, "[%s] %s\n", p.spec.name.c_str(), line.c_str());
}

void Launcher::readOutput(Proc& p, bool final_drain) {
  if (p.out_fd < 0) return;
  char buf[8192];
  while (true) {
    const ssize_t n = read(p.out_fd, buf, sizeof buf);
    if (n > 0) {
      p.partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = p.partial.find('\n')) != std::string::npos) {
        emitLine(p, p.partial.substr(0, nl));
        p.partial.erase(0, nl + 1);
      }
      continue;
    }
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      // EOF: every writer (the process and anything it forked) is gone.
      close(p.out_fd);
      p.out_fd = -1;
      final_drain = true;
    }
    break;
  }
  if (final_drain && !p.partial.empty()) {
    emitLine(p, p.partial);
    p.partial.clear();
  }
  if (opt_.echo) std::fflush(stdout);
}

void Launcher::onExit(Proc& p, int st) {
  const int code = exitCodeOf(st);
  const pid_t pid = p.pid;
  if (pid > 0) signalGroup(pid, SIGKILL);  // anything it left behind in its group
  p.pid = 0;
  p.exit_code = code;
  if (p.out_fd >= 0) readOutput(p, false);
  if (p.log) {
    std::fprintf(p.log, "[ms-launch] exited with code %d\n", code);
    std::fflush(p.log);
  }
  if (stopping_) {
    p.state = State::Stopped;
    say("%s stopped (code %d)", p.spec.name.c_str(), code);
    return;
  }
  const bool failure = code != 0;
  const bool restart = p.spec.restart == RestartPolicy::Always ||
                       (p.spec.restart == RestartPolicy::OnFailure && failure);
  if (restart && p.restarts < p.spec.max_retries) {
    const double delay =
        std::min(p.spec.max_backoff_s, p.spec.backoff_s * std::pow(2.0, p.restarts));
    p.state = State::Backoff;
    p.next_start = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(delay));
    say("%s exited with code %d: restart %d of %d in %.2f s", p.spec.name.c_str(), code,
        p.restarts + 1, p.spec.max_retries, delay);
  } else {
    p.state = failure ? State::Failed : State::Exited;
    if (restart)
      say("%s exited with code %d: giving up after %d restarts", p.spec.name.c_str(), code,
          p.restarts);
    else
      say("%s exited with code %d", p.spec.name.c_str(), code);
    if (p.spec.required) {
      if (!have_exit_code_) {
        have_exit_code_ = true;
        exit_code_ = code;
      }
      beginStop("required process " + p.spec.name + " ended (code " + std::to_string(code) + ")");
    }
  }
  publishStatus();
}

void Launcher::beginStop(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  say("stopping: %s", why.c_str());
  const auto now = Clock::now();
  for (auto& p : procs_) {
    if (p.state == State::Pending || p.state == State::Backoff) {
      p.state = State::Stopped;
    } else if (p.state == State::Running && p.pid > 0) {
      signalGroup(p.pid, p.spec.stop_signal);
      p.stop_sent = true;
      p.kill_at = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(p.spec.grace_s));
    }
  }
  publishStatus();
}

void Launcher::reap() {
  while (true) {
    int st = 0;
    const pid_t r = waitpid(-1, &st, WNOHANG);
    if (r <= 0) break;
    for (auto& p : procs_)
      if (p.pid == r) {
        onExit(p, st);
        break;
      }
  }
}

bool Launcher::anyActive() const {
  for (const auto& p : procs_)
    if (p.state == State::Pending || p.state == State::Running || p.state == State::Backoff)
      return true;
  return false;
}

void Launcher::publishStatus() {
  if (!lcm_) return;
  motionstack::procman_status_t m;
  m.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                std::chrono::system_clock::now().time_since_epoch())
                .count();
  m.launch = spec_.name;
  const auto now = Clock::now();
  for (auto& p : procs_) {
    motionstack::process_status_t s;
    s.name = p.spec.name;
    s.group = p.spec.group;
    s.pid = p.pid > 0 ? p.pid : p.last_pid;
    s.state = stateName(p.state);
    s.restarts = p.restarts;
    s.exit_code = p.exit_code;
    s.cpu = 0;
    s.rss = 0;
    if (p.pid > 0) {
      const ProcStats ps = readProcStats(p.pid);
      if (ps.ok) {
        const double dt = std::chrono::duration<double>(now - p.last_cpu_t).count();
        if (dt > 0.05) {
          s.cpu = std::max(0.0, (ps.cpu_s - p.last_cpu_s) / dt);
          p.last_cpu_s = ps.cpu_s;
          p.last_cpu_t = now;
        }
        s.rss = ps.rss;
      }
    }
    m.procs.push_back(s);
  }
  m.n = static_cast<int32_t>(m.procs.size());
  lcm_->publish("PROCMAN_STATUS", &m);
}

int Launcher::run() {
  std::error_code ec;
  std::filesystem::create_directories(opt_.log_dir, ec);
  launcher_log_ = std::fopen((opt_.log_dir + "/ms-launch.log").c_str(), "w");
  setvbuf(stdout, nullptr, _IOLBF, 0);

  lcm_ = std::make_unique<ms::Bus>(opt_.lcm_url);
  if (!lcm_->good()) {
    say("error: cannot open LCM on %s (is UDP multicast routed? Fix: ip route add 224.0.0.0/4 "
        "dev lo); nothing started",
        opt_.lcm_url.c_str());
    return 1;
  }
  for (auto& p : procs_) {
    if (p.spec.after_channel.empty()) continue;
    Proc* pp = &p;
    // On the port where the channel lives (a robot channel is not on the base port).
    lcm::LCM* l = lcm_->at(p.spec.after_channel);
    if (!l) {
      say("error: cannot open LCM for after_channel %s; nothing started",
          p.spec.after_channel.c_str());
      return 1;
    }
    l->subscribeFunction(
        regexEscape(p.spec.after_channel),
        +[](const lcm::ReceiveBuffer*, const std::string&, Proc* q) { q->channel_seen = true; },
        pp);
    if (std::find(watched_.begin(), watched_.end(), l) == watched_.end()) watched_.push_back(l);
  }

  if (pipe2(g_sig_pipe, O_CLOEXEC | O_NONBLOCK) != 0) return 1;
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGCHLD, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  say("launch '%s' from %s: %zu processes, LCM_DEFAULT_URL=%s, logs in %s", spec_.name.c_str(),
      spec_.file.c_str(), procs_.size(), opt_.lcm_url.c_str(), opt_.log_dir.c_str());
  next_status_ = Clock::now();
  int handled_signals = 0;
  bool forced = false;
  Clock::time_point first_signal = Clock::now();
  while (true) {
    const auto now = Clock::now();
    if (g_stop_signals > handled_signals) {
      handled_signals = g_stop_signals;
      if (!stopping_) {
        beginStop("signal received");
        first_signal = now;
      } else if (!forced && now - first_signal > std::chrono::seconds(1)) {
        // A repeated signal (not the duplicate a shell or `timeout` forwards at once).
        forced = true;
        say("second signal: killing everything now");
        for (auto& p : procs_)
          if (p.pid > 0) signalGroup(p.pid, SIGKILL);
      }
    }
    reap();
    if (!stopping_) {
      for (auto& p : procs_) {
        if (stopping_) break;
        if (p.state == State::Backoff && now >= p.next_start) {
          ++p.restarts;
          startProcess(p);
        } else if (p.state == State::Pending) {
          std::string failed;
          if (depsSatisfied(p, &failed)) {
            if (!p.ready_seen) {
              p.ready_seen = true;
              p.ready_since = now;
            }
            if (std::chrono::duration<double>(now - p.ready_since).count() >= p.spec.delay_s)
              startProcess(p);
          } else if (!failed.empty()) {
            p.state = State::Failed;
            p.exit_code = -1;
            say("%s not started: dependency %s ended", p.spec.name.c_str(), failed.c_str());
            if (p.spec.required) {
              if (!have_exit_code_) have_exit_code_ = true, exit_code_ = 1;
              beginStop("required process " + p.spec.name + " cannot start");
            }
          }
        }
      }
    }
    if (stopping_) {
      bool running = false;
      for (auto& p : procs_) {
        if (p.pid <= 0) continue;
        running = true;
        if (Clock::now() >= p.kill_at) {
          say("%s did not stop within %.1f s: SIGKILL", p.spec.name.c_str(), p.spec.grace_s);
          signalGroup(p.pid, SIGKILL);
          p.kill_at = Clock::now() + std::chrono::hours(1);
        }
      }
      if (!running) break;
    } else if (!anyActive()) {
      break;
    }
    if (Clock::now() >= next_status_) {
      publishStatus();
      next_status_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(opt_.status_period_s));
    }

    // Sleep until output, an LCM message, a signal, or the next timed event.
    double timeout = std::max(0.0, secondsUntil(next_status_));
    for (const auto& p : procs_) {
      if (p.state == State::Backoff)
        timeout = std::min(timeout, std::max(0.0, secondsUntil(p.next_start)));
      if (p.state == State::Pending && p.ready_seen)
        timeout = std::min(
            timeout,
            std::max(0.0, p.spec.delay_s -
                              std::chrono::duration<double>(Clock::now() - p.ready_since).count()));
      if (p.pid > 0 && p.stop_sent)
        timeout = std::min(timeout, std::max(0.0, secondsUntil(p.kill_at)));
    }
    timeout = std::min(timeout, 0.2);
    std::vector<pollfd> fds;
    std::vector<Proc*> owners;
    fds.push_back({g_sig_pipe[0], POLLIN, 0});
    owners.push_back(nullptr);
    for (lcm::LCM* l : watched_) {
      fds.push_back({l->getFileno(), POLLIN, 0});
      owners.push_back(nullptr);
    }
    const std::size_t first_out = fds.size();
    for (auto& p : procs_)
      if (p.out_fd >= 0) {
        fds.push_back({p.out_fd, POLLIN, 0});
        owners.push_back(&p);
      }
    const int n = poll(fds.data(), fds.size(), static_cast<int>(std::ceil(timeout * 1000.0)));
    if (n > 0) {
      if (fds[0].revents) {
        char buf[64];
        while (read(g_sig_pipe[0], buf, sizeof buf) > 0) {
        }
      }
      for (std::size_t i = 1; i < first_out; ++i)
        if (fds[i].revents & POLLIN) watched_[i - 1]->handleTimeout(0);
      for (std::size_t i = first_out; i < fds.size(); ++i)
        if (fds[i].revents) readOutput(*owners[i], false);
    }
  }
  for (auto& p : procs_)
    if (p.out_fd >= 0) readOutput(p, true);
  publishStatus();
  int code = exit_code_;
  if (!have_exit_code_) {
    code = 0;
    if (g_stop_signals == 0)
      for (const auto& p : procs_)
        if (p.state == State::Failed) code = 1;
  }
  say("launch '%s' ended with code %d", spec_.name.c_str(), code);
  return code;
}

}  // namespace ms::launch
