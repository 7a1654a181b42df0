// The command-line conventions of every executable (ms::Cli on CLI11): --version prints
// the project version and git hash; a misspelt option exits 2 with "did you mean";
// --opt=value works; ms-logger -f is --force (as lcm-logger), never a file named "-f";
// ms-launch --set of a variable the launch file does not have is an error.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "viewer_support.h"

using namespace ms::test;

namespace {
struct Case {
  const char* exe;
  const char* misspelt;  // a near miss of one of its options
  const char* meant;
};
// Table: the executables and one option each (ms::Cli tools and the CLI11 tools).
const Case kCases[] = {
    {"ms-sim", "--realtme", "--realtime"},    {"ms-scenario", "--no-plot", "--no-plots"},
    {"ms-launch", "--isolatd", "--isolated"}, {"ms-logger", "--forse", "--force"},
    {"ms-arbiter", "--robt", "--robot"},      {"ms-report", "--outt", "--out"},
};
}  // namespace

TEST(CliConventions, VersionAndDidYouMeanEverywhere) {
  const std::string dir = tempDir("cli");
  ProcessGroup pg(ms::isolatedUrl());
  int checked = 0;
  for (const auto& c : kCases) {
    if (!std::filesystem::exists(bin(c.exe))) continue;  // not built in this tree
    ++checked;
    ToolRun r = runTool(pg, c.exe, {"--version"}, dir + "/v.out");
    EXPECT_EQ(r.code, 0) << c.exe << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(c.exe) + " 0.1 (git "), std::string::npos) << r.out;
    r = runTool(pg, c.exe, {"x.yaml", c.misspelt, "1"}, dir + "/m.out");
    EXPECT_EQ(r.code, 2) << c.exe << ": " << r.out;
    EXPECT_NE(r.out.find(std::string("unknown option ") + c.misspelt + " (did you mean " + c.meant +
                         "?)"),
              std::string::npos)
        << c.exe << ": " << r.out;
  }
  EXPECT_GE(checked, 4);
  // The CLI11-native tools: --version too.
  for (const char* exe : {"ms-log", "ms-topic", "ms-view"}) {
    ToolRun r = runTool(pg, exe, {"--version"}, dir + "/v.out");
    EXPECT_EQ(r.code, 0) << exe << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(exe) + " 0.1 (git "), std::string::npos) << r.out;
  }
}

TEST(CliConventions, LoggerShortForceAndLaunchUnknownSet) {
  const std::string dir = tempDir("cli_tools");
  ProcessGroup pg(ms::isolatedUrl());
  // -f is --force: with an existing FILE it records into FILE (not into "-f").
  const std::string log = dir + "/run.lcm";
  std::ofstream(log) << "old";
  const pid_t p = pg.spawn(bin("ms-logger"), {"-f", log}, dir + "/logger.out");
  for (int i = 0; i < 100 && readFile(log) == "old"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!pg.alive(p)) break;
    // Something to record.
    ms::Bus l(pg.url());
    l.publish("X", "abcdefgh", 8);
  }
  EXPECT_TRUE(pg.alive(p)) << readFile(dir + "/logger.out");
  pg.stop(p);
  EXPECT_NE(readFile(log), "old") << "ms-logger -f did not overwrite FILE";
  EXPECT_FALSE(std::filesystem::exists("-f"));
  // An option given a value it does not take, and --opt=value.
  ToolRun r = runTool(pg, "ms-logger", {"--force=yes", log}, dir + "/fv.out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("option --force takes no value"), std::string::npos) << r.out;

  r = runTool(pg, "ms-launch", {src("robots/omni3/stack.yaml"), "--set", "robt=omni2"},
              dir + "/l.out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(
      r.out.find(
          "has no variable 'robt' (not under vars:, never used as ${robt}) (did you mean robot?)"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("nothing started"), std::string::npos) << r.out;
}
