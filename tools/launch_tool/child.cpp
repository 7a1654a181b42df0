#include "child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ms/proc_stat.h"

extern char** environ;

namespace ms::launch {

pid_t spawnChild(const SpawnOptions& o, int* out_fd, std::string* err) {
  // Everything the child needs is prepared before fork(): after it, only
  // async-signal-safe calls until execve().
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq);
    if (!o.env.count(k)) env_store.push_back(kv);
  }
  for (const auto& [k, v] : o.env) env_store.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_store;
  argv_store.push_back(o.exe);
  for (const auto& a : o.args) argv_store.push_back(a);
  std::vector<char*> argv;
  for (auto& s : argv_store) argv.push_back(s.data());
  argv.push_back(nullptr);

  int out_pipe[2] = {-1, -1};
  if (o.pipe_output && pipe2(out_pipe, O_CLOEXEC) != 0) {
    if (err) *err = std::string("pipe: ") + std::strerror(errno);
    return -1;
  }
  int file_fd = -1;
  if (!o.output_file.empty()) {
    file_fd = open(o.output_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (file_fd < 0) {
      if (err) *err = "cannot open " + o.output_file + ": " + std::strerror(errno);
      if (out_pipe[0] >= 0) close(out_pipe[0]), close(out_pipe[1]);
      return -1;
    }
  }
  int exec_pipe[2];
  if (pipe2(exec_pipe, O_CLOEXEC) != 0) {
    if (err) *err = std::string("pipe: ") + std::strerror(errno);
    return -1;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    if (err) *err = std::string("fork: ") + std::strerror(errno);
    return -1;
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // Restore default signal dispositions and an empty mask for the new program.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    signal(SIGCHLD, SIG_DFL);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, 0);
    if (o.pipe_output) {
      dup2(out_pipe[1], 1);
      dup2(out_pipe[1], 2);
    } else if (file_fd >= 0) {
      dup2(file_fd, 1);
      dup2(file_fd, 2);
    } else if (!o.inherit_output) {
      const int nul = open("/dev/null", O_WRONLY);
      if (nul >= 0) dup2(nul, 1), dup2(nul, 2);
    }
    if (!o.cwd.empty() && chdir(o.cwd.c_str()) != 0) {
      const int e = errno;
      (void)!write(exec_pipe[1], "c", 1);
      (void)!write(exec_pipe[1], &e, sizeof e);
      _exit(127);
    }
    execve(o.exe.c_str(), argv.data(), envp.data());
    const int e = errno;
    (void)!write(exec_pipe[1], "x", 1);
    (void)!write(exec_pipe[1], &e, sizeof e);
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: no race with an early signalGroup()
  close(exec_pipe[1]);
  if (file_fd >= 0) close(file_fd);
  if (o.pipe_output) close(out_pipe[1]);
  char what = 0;
  int e = 0;
  ssize_t n;
  do {
    n = read(exec_pipe[0], &what, 1);
  } while (n < 0 && errno == EINTR);
  if (n == 1) {
    while (read(exec_pipe[0], &e, sizeof e) < 0 && errno == EINTR) {
    }
  }
  close(exec_pipe[0]);
  if (n == 1) {
    int st;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (o.pipe_output) close(out_pipe[0]);
    if (err)
      *err = (what == 'c' ? "cannot chdir to " + o.cwd + ": " : "cannot execute " + o.exe + ": ") +
             std::strerror(e);
    return -1;
  }
  if (out_fd) *out_fd = o.pipe_output ? out_pipe[0] : -1;
  return pid;
}

void signalGroup(pid_t pid, int sig) {
  if (pid <= 0) return;
  kill(-pid, sig);
  kill(pid, sig);
}

int exitCodeOf(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

ProcStats readProcStats(pid_t pid) {
  ProcStats s;
  const auto v = ms::procStatFields(pid, 14, 15);  // utime, stime
  if (v.empty()) return s;
  const long long utime = v[0], stime = v[1];
  const long hz = sysconf(_SC_CLK_TCK);
  s.cpu_s = static_cast<double>(utime + stime) / static_cast<double>(hz > 0 ? hz : 100);
  std::ifstream m("/proc/" + std::to_string(pid) + "/statm");
  long size = 0, resident = 0;
  if (m >> size >> resident) s.rss = resident * sysconf(_SC_PAGESIZE);
  s.ok = true;
  return s;
}

}  // namespace ms::launch
