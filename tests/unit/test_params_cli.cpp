#include <gtest/gtest.h>

#include <fstream>

#include "ms/cli.h"
#include "ms/params.h"

using ms::ParamError;
using ms::Params;

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParamError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Params, ReadsValuesAndDefaults) {
  const Params p =
      Params::parse("gain: 2.5\nname: omni\nlist: [1, 2, 3]\nsub:\n  k: 4\n", "t.yaml");
  EXPECT_DOUBLE_EQ(p.get<double>("gain"), 2.5);
  EXPECT_EQ(p.get<std::string>("name"), "omni");
  EXPECT_EQ(p.get<std::vector<double>>("list").size(), 3u);
  EXPECT_EQ(p["sub"].get<int>("k"), 4);
  EXPECT_DOUBLE_EQ(p.get<double>("missing", 7.0), 7.0);
  EXPECT_TRUE(p.has("sub"));
  EXPECT_FALSE(p.has("nope"));
}

TEST(Params, ErrorsNameFileLineAndKey) {
  const Params p = Params::parse("a: 1\nsub:\n  speed: fast\n", "robot.yaml");
  const std::string e = errorOf([&] { p["sub"].get<double>("speed"); });
  EXPECT_NE(e.find("robot.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("sub.speed"), std::string::npos) << e;
  EXPECT_NE(e.find("'fast'"), std::string::npos) << e;
  const std::string m = errorOf([&] { p.get<double>("gain"); });
  EXPECT_NE(m.find("robot.yaml"), std::string::npos) << m;
  EXPECT_NE(m.find("gain"), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
  // A present optional value of the wrong type is an error, not the default.
  EXPECT_NE(errorOf([&] { p["sub"].get<double>("speed", 1.0); }), "");
}

TEST(Params, UnknownKeyAndParseErrors) {
  const Params p = Params::parse("name: x\nduraton_s: 3\n", "s.yaml");
  const std::string e = errorOf([&] { p.requireOnly({"name", "duration_s"}); });
  EXPECT_NE(e.find("s.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("duraton_s"), std::string::npos) << e;
  const std::string pe = errorOf([] { Params::parse("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_NE(pe.find("bad.yaml:"), std::string::npos) << pe;
  const std::string fe = errorOf([] { Params::load("/nonexistent/file.yaml"); });
  EXPECT_NE(fe.find("/nonexistent/file.yaml"), std::string::npos) << fe;
  EXPECT_NE(errorOf([] { Params::parse("x: .nan\n").get<double>("x"); }), "");
}

TEST(Cli, StandardOptionsAndErrors) {
  ms::Cli cli("prog", "test");
  double gain = 1.0;
  bool verbose = false;
  std::string file;
  cli.option("--gain", "G", "gain", &gain);
  cli.flag("--verbose", "talk", &verbose);
  cli.positional("FILE", "input", &file);
  {
    const char* argv[] = {"prog",    "in.yaml", "--gain",    "2.5",
                          "--robot", "omni1",   "--verbose", "--lcm-url=udpm://239.255.76.67:9999"};
    EXPECT_EQ(cli.tryParse(8, const_cast<char**>(argv)), "");
  }
  EXPECT_DOUBLE_EQ(gain, 2.5);
  EXPECT_TRUE(verbose);
  EXPECT_EQ(file, "in.yaml");
  EXPECT_EQ(cli.robot, "omni1");
  EXPECT_EQ(cli.lcm_url, "udpm://239.255.76.67:9999");
  {
    const char* argv[] = {"prog", "x", "--bogus"};
    EXPECT_NE(cli.tryParse(3, const_cast<char**>(argv)).find("--bogus"), std::string::npos);
  }
  {
    const char* argv[] = {"prog", "x", "--gain", "abc"};
    EXPECT_NE(cli.tryParse(4, const_cast<char**>(argv)).find("abc"), std::string::npos);
  }
  {
    const char* argv[] = {"prog"};
    EXPECT_NE(cli.tryParse(1, const_cast<char**>(argv)).find("FILE"), std::string::npos);
  }
  {
    const char* argv[] = {"prog", "--help"};
    EXPECT_EQ(cli.tryParse(2, const_cast<char**>(argv)), "help");
  }
  EXPECT_NE(cli.usage().find("--params"), std::string::npos);
}

TEST(Cli, WrongFlagExitsWithCode2) {
  auto run = [] {
    ms::Cli cli("prog", "test");
    const char* argv[] = {"prog", "--nope"};
    cli.parse(2, const_cast<char**>(argv));
  };
  EXPECT_EXIT(run(), ::testing::ExitedWithCode(2), "unknown option --nope");
}
