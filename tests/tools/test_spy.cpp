// tools/spy builds a jar of every message type that the JVM can load next to lcm.jar.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "harness.h"
#include "ms/lcm_url.h"

using namespace ms::test;

TEST(Spy, BuildsALoadableTypesJar) {
  if (access("/usr/share/java/lcm.jar", R_OK) != 0 || system("command -v javac >/dev/null") != 0)
    GTEST_SKIP() << "liblcm-java / a JDK not installed (tools/spy would install them)";
  const std::string dir = tempDir("spy");
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t p = pg.spawn("/bin/bash", {src("tools/spy"), "--jar-only"}, dir + "/spy.out",
                           {{"BUILD_DIR", dir}});
  auto code = pg.wait(p, 180);
  ASSERT_TRUE(code);
  ASSERT_EQ(*code, 0) << readFile(dir + "/spy.out");
  const std::string jar = dir + "/spy/motionstack-types.jar";
  ASSERT_TRUE(std::filesystem::exists(jar)) << readFile(dir + "/spy.out");
  // Every .lcm type is in the jar, and the JVM loads one against lcm.jar.
  const std::string list = dir + "/list.txt";
  ASSERT_EQ(
      system(("unzip -l " + jar + " > " + list + " 2>&1 || jar tf " + jar + " > " + list).c_str()),
      0);
  const std::string classes = readFile(list);
  for (const auto& e : std::filesystem::directory_iterator(src("lcmtypes"))) {
    if (e.path().extension() != ".lcm") continue;
    EXPECT_NE(classes.find("motionstack/" + e.path().stem().string() + ".class"), std::string::npos)
        << e.path();
  }
  std::ofstream(dir + "/Check.java")
      << "public class Check { public static void main(String[] a) throws Exception {\n"
         "  motionstack.robot_state_t s = new motionstack.robot_state_t(); s.x = 1.5; s.robot = "
         "\"omni1\";\n"
         "  java.io.ByteArrayOutputStream b = new java.io.ByteArrayOutputStream();\n"
         "  s.encode(new java.io.DataOutputStream(b));\n"
         "  System.out.println(\"encoded \" + b.size()); } }\n";
  const std::string cp = "/usr/share/java/lcm.jar:" + jar;
  const std::string cmd = "cd " + dir + " && javac -cp " + cp + " Check.java && java -cp " + cp +
                          ":. Check > " + dir + "/check.out 2>&1";
  ASSERT_EQ(system(cmd.c_str()), 0) << readFile(dir + "/check.out");
  EXPECT_NE(readFile(dir + "/check.out").find("encoded "), std::string::npos);
}
