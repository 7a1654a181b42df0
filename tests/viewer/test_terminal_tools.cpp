// ms-log and ms-topic: channels, counts, rates and decoded messages of a real lock-step
// scenario log and of a live isolated bus; a clear line for a type that is not ours; a
// damaged log is reported with its offset; --follow reads a log while it grows.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "motionstack/robot_state_t.hpp"
#include "motionstack/task_t.hpp"
#include "viewer_support.h"

using namespace ms::test;
using nlohmann::json;

namespace {

// The row of `channel` in a table printed by ms-log info / ms-topic list.
std::string row(const std::string& out, const std::string& channel) {
  for (const auto& l : lines(out))
    if (l.rfind(channel + " ", 0) == 0) return l;
  return "";
}

std::vector<json> jsonLines(const std::string& out) {
  std::vector<json> v;
  for (const auto& l : lines(out))
    if (!l.empty() && l[0] == '{') v.push_back(json::parse(l));
  return v;
}

}  // namespace

TEST(LogTool, InfoEchoCutOnAScenarioLog) {
  const std::string dir = tempDir("logtool");
  const std::string log = scenarioLog(dir, 1.0);
  {
    // A message of a type motionstack does not know, appended to the run's log (a scenario
    // log holds LCM_SELF_TEST only when the logger happened to start before another
    // process's LCM: not since the stacks start while the logger starts).
    lcm::LogFile f(log, "a");
    ASSERT_TRUE(f.good());
    uint8_t data[16] = {0x6c, 0x63, 0x6d, 0x20, 0x73, 0x65, 0x6c, 0x66, 1, 2, 3, 4, 5, 6, 7, 8};
    lcm::LogEvent ev;
    ev.eventnum = 0;
    ev.timestamp = 0;
    ev.channel = "FOREIGN";
    ev.datalen = sizeof data;
    ev.data = data;
    f.writeEvent(&ev);
  }
  ProcessGroup pg(ms::isolatedUrl());

  // info: 1 s at 50 Hz = 51 ticks (t = 0 .. 1.0), by the messages' own clock 50 Hz.
  ToolRun r = runTool(pg, "ms-log", {"info", log}, dir + "/info.out");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string st = row(r.out, "dd1.STATE");
  EXPECT_TRUE(std::regex_search(st, std::regex(R"(robot_state_t\s+51\s+\S+\s+50\.00\s)"))) << r.out;
  EXPECT_NE(row(r.out, "SIM_STATUS").find("sim_status_t"), std::string::npos) << r.out;
  EXPECT_NE(row(r.out, "dd1.TASK").find("task_t"), std::string::npos) << r.out;
  // A message that is not a motionstack type: said so, with its fingerprint.
  EXPECT_NE(row(r.out, "FOREIGN").find("unknown type 0x6c636d2073656c66"), std::string::npos)
      << r.out;

  r = runTool(pg, "ms-log", {"info", log, "--json"}, dir + "/info.json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json info = json::parse(r.out);
  EXPECT_EQ(info["channels"]["dd1.STATE"]["count"], 51);
  EXPECT_NEAR(info["channels"]["dd1.STATE"]["msg_rate_hz"].get<double>(), 50.0, 1e-6);
  EXPECT_EQ(info["channels"]["dd1.ACTUATION"]["type"], "actuation_t");

  // echo --json: the STATE stream decodes to the scenario's pose, in order of utime.
  r = runTool(pg, "ms-log", {"echo", log, R"(dd1\.STATE)", "--json"}, dir + "/echo.out");
  ASSERT_EQ(r.code, 0) << r.out;
  auto msgs = jsonLines(r.out);
  ASSERT_EQ(msgs.size(), 51u) << r.out;
  EXPECT_EQ(msgs[0]["type"], "robot_state_t");
  EXPECT_EQ(msgs[0]["msg"]["robot"], "dd1");
  EXPECT_NEAR(msgs[0]["msg"]["x"].get<double>(), kRobotX, 1e-9);
  EXPECT_NEAR(msgs[0]["msg"]["y"].get<double>(), kRobotY, 1e-9);
  EXPECT_NEAR(msgs[0]["msg"]["theta"].get<double>(), kRobotTheta, 1e-9);
  EXPECT_EQ(msgs[50]["msg"]["utime"], 1000000);

  // Nested types (SIM_STATUS bodies) in YAML, and the -n limit.
  r = runTool(pg, "ms-log", {"echo", log, "SIM_STATUS", "-n", "1"}, dir + "/yaml.out");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n') > 10, true) << r.out;
  EXPECT_NE(r.out.find("--- SIM_STATUS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  - name: obstacle0"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--- SIM_STATUS", 5), std::string::npos) << "only one message: " << r.out;
  r = runTool(pg, "ms-log", {"echo", log, "FOREIGN", "-n", "1"}, dir + "/unk.out");
  EXPECT_NE(r.out.find("# unknown type (fingerprint 0x"), std::string::npos) << r.out;

  // cut: only the robot's channels of the first half second of sim time are kept.
  const std::string cut = dir + "/cut.lcm";
  r = runTool(pg, "ms-log", {"cut", log, "-o", cut, "--channels", R"(dd1\..*)"}, dir + "/cut.out");
  ASSERT_EQ(r.code, 0) << r.out;
  r = runTool(pg, "ms-log", {"info", cut, "--json"}, dir + "/cutinfo.json");
  const json ci = json::parse(r.out);
  EXPECT_EQ(ci["channels"].count("SIM_STATUS"), 0u) << r.out;
  EXPECT_EQ(ci["channels"]["dd1.STATE"]["count"], 51) << r.out;
  EXPECT_EQ(ci["channels"]["dd1.TASK"]["count"], 1) << r.out;
}

TEST(LogTool, UsageAndDamagedLogs) {
  const std::string dir = tempDir("logtool_bad");
  ProcessGroup pg(ms::isolatedUrl());
  EXPECT_EQ(runTool(pg, "ms-log", {}, dir + "/a.out").code, 2);
  EXPECT_EQ(runTool(pg, "ms-log", {"infoo", "x.lcm"}, dir + "/a.out").code, 2);
  EXPECT_EQ(runTool(pg, "ms-log", {"echo", "x.lcm", "--jsn"}, dir + "/a.out").code, 2);
  ToolRun r = runTool(pg, "ms-log", {"info", dir + "/missing.lcm"}, dir + "/a.out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  EXPECT_EQ(runTool(pg, "ms-log", {"--help"}, dir + "/a.out").code, 0);

  // Two good events, then a header whose data length is 0x7fffffff (lcm::LogFile would
  // calloc 2 GB): the good events are listed, the damage is named with its offset.
  const std::string log = dir + "/damaged.lcm";
  {
    lcm::LogFile f(log, "w");
    motionstack::robot_state_t s{};
    s.robot = "r";
    for (int k = 0; k < 2; ++k) {
      s.utime = k * 20000;
      std::vector<uint8_t> buf(s.getEncodedSize());
      s.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent ev{};
      ev.timestamp = 1000 + k;
      ev.channel = "r.STATE";
      ev.datalen = static_cast<int32_t>(buf.size());
      ev.data = buf.data();
      f.writeEvent(&ev);
    }
  }
  const auto good_size = std::filesystem::file_size(log);
  {
    std::FILE* f = std::fopen(log.c_str(), "ab");
    const uint8_t hdr[28] = {0xED, 0xA1, 0xDA, 0x01, 0, 0,    0, 0, 0, 0, 0,    2,    0,    0,
                             0,    0,    0,    0,    3, 0xE8, 0, 0, 0, 1, 0x7f, 0xff, 0xff, 0xff};
    std::fwrite(hdr, 1, sizeof hdr, f);
    std::fwrite("X", 1, 1, f);
    std::fclose(f);
  }
  r = runTool(pg, "ms-log", {"info", log}, dir + "/dmg.out");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("damaged log at offset " + std::to_string(good_size)), std::string::npos)
      << r.out;
  EXPECT_TRUE(std::regex_search(row(r.out, "r.STATE"), std::regex(R"(robot_state_t\s+2\s)")))
      << r.out;
}

TEST(LogTool, FollowPrintsEventsAppendedToAGrowingLog) {
  const std::string dir = tempDir("logtool_follow");
  const std::string log = dir + "/grow.lcm";
  lcm::LogFile f(log, "w");
  auto put = [&](int64_t utime) {
    motionstack::task_t t{};
    t.utime = utime;
    t.robot = "r";
    t.task = "stabilize";
    std::vector<uint8_t> buf(t.getEncodedSize());
    t.encode(buf.data(), 0, static_cast<int>(buf.size()));
    lcm::LogEvent ev{};
    ev.timestamp = utime;
    ev.channel = "r.TASK";
    ev.datalen = static_cast<int32_t>(buf.size());
    ev.data = buf.data();
    f.writeEvent(&ev);
    std::fflush(f.getFilePtr());
  };
  put(1);
  ProcessGroup pg(ms::isolatedUrl());
  const std::string out = dir + "/follow.out";
  const pid_t p = pg.spawn(bin("ms-log"), {"echo", log, "--follow", "--json"}, out);
  auto waitLines = [&](std::size_t n) {
    for (int i = 0; i < 200 && jsonLines(readFile(out)).size() < n; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return jsonLines(readFile(out)).size();
  };
  EXPECT_EQ(waitLines(1), 1u);
  put(2);
  put(3);
  EXPECT_EQ(waitLines(3), 3u) << readFile(out);
  EXPECT_TRUE(pg.alive(p)) << "--follow keeps reading";
  EXPECT_EQ(pg.stop(p), 0);
  const auto m = jsonLines(readFile(out));
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[2]["msg"]["utime"], 3);
}

TEST(Topic, ListEchoHzInfoOnALiveBus) {
  const std::string dir = tempDir("topic");
  ProcessGroup pg(ms::isolatedUrl());
  // Placed as every module places channels: bot.STATE on robot bot's port, OTHER on the
  // world port (ms-topic listens on both).
  ms::Bus l(pg.url());
  // A publisher thread: 50 robot states per second and a foreign message.
  std::atomic<bool> stop{false};
  std::thread pub([&] {
    motionstack::robot_state_t s{};
    s.robot = "bot";
    s.x = 1.25;
    int k = 0;
    while (!stop) {
      s.utime = 20000LL * k++;
      l.publish("bot.STATE", &s);
      const uint8_t foreign[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
      if (k % 10 == 0) l.publish("OTHER", foreign, sizeof foreign);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  ToolRun r = runTool(pg, "ms-topic", {"list", "--duration", "1.5"}, dir + "/list.out");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(row(r.out, "bot.STATE").find("robot_state_t"), std::string::npos) << r.out;
  EXPECT_NE(row(r.out, "OTHER").find("unknown type 0x0102030405060708"), std::string::npos)
      << r.out;

  // --robots: the world port and the listed robots' only.
  r = runTool(pg, "ms-topic", {"list", "--duration", "1.5", "--robots", "other1,other2"},
              dir + "/list_robots.out");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(row(r.out, "OTHER").find("unknown type"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("bot.STATE"), std::string::npos) << r.out;

  r = runTool(pg, "ms-topic", {"echo", R"(bot\.STATE)", "-n", "3", "--json"}, dir + "/echo.out");
  EXPECT_EQ(r.code, 0) << r.out;
  const auto m = jsonLines(r.out);
  ASSERT_EQ(m.size(), 3u) << r.out;
  EXPECT_EQ(m[0]["channel"], "bot.STATE");
  EXPECT_EQ(m[0]["msg"]["x"], 1.25);
  EXPECT_EQ(m[1]["msg"]["utime"].get<int64_t>() - m[0]["msg"]["utime"].get<int64_t>(), 20000);

  r = runTool(pg, "ms-topic", {"hz", R"(bot\.STATE)", "--duration", "2.2"}, dir + "/hz.out");
  EXPECT_EQ(r.code, 0) << r.out;
  std::smatch mm;
  ASSERT_TRUE(
      std::regex_search(r.out, mm, std::regex(R"(bot\.STATE: (\d+) messages, ([0-9.]+) Hz)")))
      << r.out;
  // Sleep-paced at 50 Hz: some tens of messages, a rate below 50 (sleep overshoots).
  EXPECT_GT(std::stoi(mm[1]), 20) << r.out;
  EXPECT_GT(std::stod(mm[2]), 10.0) << r.out;
  EXPECT_LE(std::stod(mm[2]), 51.0) << r.out;
  EXPECT_NE(r.out.find("1 s: "), std::string::npos) << "a line per second: " << r.out;

  // The rate and the gaps are of arrival times, not of when ms-topic handled a message: held
  // stopped for 0.4 s (a loaded machine), it handles the backlog at once, yet no gap is
  // shorter than the publisher's 20 ms sleep (it was 0.0 ms, and a rate of 51.5 Hz once
  // under CI load, when the gaps were taken at handling).
  {
    const pid_t h =
        pg.spawn(bin("ms-topic"), {"hz", R"(bot\.STATE)", "--duration", "2.0"}, dir + "/hz2.out");
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    ASSERT_EQ(kill(h, SIGSTOP), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    ASSERT_EQ(kill(h, SIGCONT), 0);
    const auto code = pg.wait(h, 60);
    const std::string out = readFile(dir + "/hz2.out");
    ASSERT_TRUE(code && *code == 0) << out;
    std::smatch g;
    ASSERT_TRUE(std::regex_search(
        out, g, std::regex(R"(bot\.STATE: (\d+) messages, ([0-9.]+) Hz, gap min ([0-9.]+) ms)")))
        << out;
    EXPECT_GE(std::stod(g[3]), 15.0) << out;
    EXPECT_LE(std::stod(g[2]), 51.0) << out;
  }

  r = runTool(pg, "ms-topic", {"info", R"(bot\.STATE)"}, dir + "/info.out");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("fields: utime robot x y theta"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x: 1.25"), std::string::npos) << r.out;

  EXPECT_EQ(runTool(pg, "ms-topic", {"echo"}, dir + "/u.out").code, 2);
  EXPECT_EQ(runTool(pg, "ms-topic", {"lst"}, dir + "/u.out").code, 2);
  stop = true;
  pub.join();
}
