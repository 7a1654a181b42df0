// The command-line convention of every motionstack executable:
//   --help, --version, the common options --lcm-url URL, --robot NAME, --params FILE (only
//   those the program uses: omit() the others), plus the program's own options.
// A wrong flag or a bad value prints the usage to stderr and exits with code 2.
#pragma once

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace ms {

/// "0.1 (git abc1234)": the CMake project version and the git hash at configure time.
std::string versionString();

/// An environment switch that is on unless the environment has NAME=0 (MS_LAUNCH_RT,
/// MS_LCM_DIRECT, MS_LCM_KERNEL_FILTER, MS_KEEP_FREED_MEMORY).
bool envSwitchOn(const char* name);

class Cli {
 public:
  Cli(std::string program, std::string summary, std::string default_robot = "robot1");

  void flag(const std::string& name, const std::string& help, bool* out);
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              std::string* out);
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              double* out);
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              int* out);
  /// Repeatable option collecting every value (e.g. --modules a --modules b, or
  /// --modules a b until the next flag).
  void multi(const std::string& name, const std::string& metavar, const std::string& help,
             std::vector<std::string>* out);
  void positional(const std::string& name, const std::string& help, std::string* out,
                  bool required = true);
  /// Drops common options the program does not use ("--lcm-url", "--robot", "--params"):
  /// --help no longer lists them and giving one is "unknown option" (exit 2), instead of
  /// being accepted and silently ignored. Any other name is a programming error (aborts).
  void omit(std::initializer_list<const char*> common);
  /// Whether a common option is still declared (not omitted).
  bool has(const std::string& name) const;

  /// Option names may carry a short alias: "-f,--force". --version prints versionString().
  /// Parses argv; exits 0 after --help / --version, 2 after a usage error (with a "did you
  /// mean" for a misspelt option).
  void parse(int argc, char** argv);
  /// Same, but returns an error message instead of exiting ("" on success, "help",
  /// "version").
  std::string tryParse(int argc, char** argv);
  std::string usage() const;

  std::string lcm_url;  // defaults to ms::defaultUrl()
  std::string robot;
  std::string params;  // "" when not given

 private:
  struct Opt {
    std::string name, metavar, help;
    std::function<bool(const std::string&)> set;  // false = bad value
    bool is_flag = false;
    bool is_multi = false;
  };
  struct Pos {
    std::string name, help;
    std::string* out;
    bool required;
  };
  std::string program_, summary_;
  std::vector<Opt> opts_;
  std::vector<Pos> pos_;
};

}  // namespace ms
