#include "harness.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "ms/lcm_url.h"
#include "ms/realtime.h"

namespace ms::test {

namespace {
// The test helpers (ms-test-*) live in build/test-bin: put it on PATH so ms-launch and
// ms-replay, which look for a command beside themselves and then on $PATH, find them.
const bool kTestBinOnPath = [] {
  const char* p = std::getenv("PATH");
  const std::string path = std::string(MS_TEST_BIN_DIR) + (p && *p ? std::string(":") + p : "");
  return setenv("PATH", path.c_str(), 1) == 0;
}();
}  // namespace

std::string bin(const std::string& name) {
  (void)kTestBinOnPath;
  if (name.rfind("ms-test-", 0) == 0) return std::string(MS_TEST_BIN_DIR) + "/" + name;
  return std::string(MS_BIN_DIR) + "/" + name;
}
std::string src(const std::string& rel) {
  return std::string(MS_SOURCE_DIR) + "/" + rel;
}

namespace {
// The temp dirs this test process made. Removed when the process ends and every test passed
// (a full suite left ~10 000 dirs and ~45 GB of cart logs in /tmp); kept when a test failed,
// for its logs, and with MS_KEEP_TEST_DIRS=1. Only the creating process removes them (a
// forked child that exits must not).
struct TempDirs {
  std::mutex m;
  std::vector<std::string> dirs;
  pid_t owner = getpid();
  ~TempDirs() {
    if (getpid() != owner || std::getenv("MS_KEEP_TEST_DIRS")) return;
    const auto* u = ::testing::UnitTest::GetInstance();
    if (!u || !u->Passed()) return;
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};
TempDirs& tempDirs() {
  static TempDirs t;
  return t;
}
}  // namespace

std::string tempDir(const std::string& tag) {
  std::string t = (std::filesystem::temp_directory_path() / ("ms-" + tag + "-XXXXXX")).string();
  std::vector<char> buf(t.begin(), t.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) return "/tmp";
  auto& td = tempDirs();
  std::lock_guard<std::mutex> lock(td.m);
  td.dirs.push_back(buf.data());
  return buf.data();
}

bool canUseSchedFifo() {
  if (!ms::setRealtimePriority(0, 1)) return false;
  ms::setRealtimePriority(0, 0);
  return true;
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

ProcessGroup::ProcessGroup(std::string lcm_url) : url_(std::move(lcm_url)) {}
ProcessGroup::~ProcessGroup() {
  stopAll();
}

pid_t ProcessGroup::spawn(const std::string& exe, const std::vector<std::string>& args,
                          const std::string& log_path,
                          const std::map<std::string, std::string>& env) {
  std::string log = log_path;
  if (log.empty()) {
    const std::string base = std::filesystem::path(exe).filename().string();
    log = "/tmp/ms-test-" + std::to_string(getpid()) + "-" + base + "-" +
          std::to_string(logs_.size()) + ".log";
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, 0);
    setenv("LCM_DEFAULT_URL", url_.c_str(), 1);
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", exe.c_str(), std::strerror(errno));
    _exit(127);
  }
  if (pid > 0) logs_[pid] = log;
  return pid;
}

std::string ProcessGroup::logOf(pid_t pid) const {
  auto it = logs_.find(pid);
  return it == logs_.end() ? "" : readFile(it->second);
}

static int codeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

bool ProcessGroup::alive(pid_t pid) {
  if (exited_.count(pid)) return false;
  int status = 0;
  const pid_t r = waitpid(pid, &status, WNOHANG);
  if (r == pid) {
    exited_[pid] = codeOf(status);
    return false;
  }
  return r == 0;
}

std::optional<int> ProcessGroup::wait(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    if (!alive(pid)) {
      auto it = exited_.find(pid);
      return it == exited_.end() ? std::optional<int>() : it->second;
    }
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int ProcessGroup::stop(pid_t pid, double grace_s) {
  if (!alive(pid)) return exited_.count(pid) ? exited_[pid] : -1;
  kill(pid, SIGTERM);
  if (auto c = wait(pid, grace_s)) return *c;
  kill(-pid, SIGKILL);
  kill(pid, SIGKILL);
  auto c = wait(pid, 5.0);
  return c ? *c : -1;
}

void ProcessGroup::stopAll() {
  for (const auto& [pid, log] : logs_)
    if (alive(pid)) kill(pid, SIGTERM);
  for (const auto& [pid, log] : logs_) stop(pid, 3.0);
}

Listener::Listener(const std::string& url) : lcm_(url) {
  lcm_.setDefaultQueueCapacity(100000);  // pattern subscriptions span several ports
}

Listener::~Listener() {
  for (auto* s : listen_subs_) lcm_.unsubscribe(s);
}

void Listener::listen(const std::string& channel) {
  if (buffered_.count(channel)) return;
  auto* q = &buffered_[channel];
  auto* s = lcm_.subscribeFunction(
      channel,
      +[](const lcm::ReceiveBuffer* rb, const std::string&, std::deque<std::vector<uint8_t>>* q) {
        const auto* p = static_cast<const uint8_t*>(rb->data);
        q->emplace_back(p, p + rb->data_size);
      },
      q);
  if (s) s->setQueueCapacity(100000);
  listen_subs_.push_back(s);
}

}  // namespace ms::test
