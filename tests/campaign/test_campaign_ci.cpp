// The CI-sized campaign: for each family, ms-campaign runs the worlds listed in
// tools/campaign/README.md's "CI subset" table through the real stacks (lock-step) and
// the summary must exist, count every world, and pass at least the documented rate.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "harness.h"
#include "ms/lcm_url.h"

using namespace ms::test;

namespace {

struct CiRow {
  int n = 0, seed = 0, pass = 0;
};

// Rows "| family | worlds | seed | pass/worlds |" under "## CI subset" in the README.
std::map<std::string, CiRow> readmeRows() {
  std::ifstream f(src("tools/campaign/README.md"));
  std::map<std::string, CiRow> rows;
  std::string line;
  bool in = false;
  const std::regex row(
      R"(^\|\s*`?(\w+)`?\s*\|\s*(\d+)\s*\|\s*(\d+)\s*\|\s*(\d+)\s*/\s*(\d+)\s*\|)");
  while (std::getline(f, line)) {
    if (line.rfind("## ", 0) == 0) in = line.find("CI subset") != std::string::npos;
    std::smatch m;
    if (in && std::regex_search(line, m, row))
      rows[m[1]] = {std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4])};
  }
  return rows;
}

void runFamily(const std::string& family) {
  const auto rows = readmeRows();
  ASSERT_TRUE(rows.count(family)) << "tools/campaign/README.md has no CI subset row for " << family;
  const CiRow r = rows.at(family);
  const std::string dir = tempDir("campaign_ci_" + family);
  ProcessGroup pg(ms::isolatedUrl());
  const pid_t pid = pg.spawn(bin("ms-campaign"),
                             {family, "--n", std::to_string(r.n), "--seed", std::to_string(r.seed),
                              "--jobs", "1", "--out", dir + "/out"},
                             dir + "/campaign.out");
  const auto code = pg.wait(pid, 600);
  ASSERT_TRUE(code.has_value()) << "ms-campaign did not finish; see " << dir;
  EXPECT_EQ(*code, 0) << "see " << dir << "/campaign.out";
  std::ifstream sf(dir + "/out/summary.json");
  ASSERT_TRUE(sf.good()) << "no summary.json in " << dir;
  const auto s = nlohmann::json::parse(sf);
  EXPECT_EQ(s["n_run"].get<int>(), r.n);
  EXPECT_GE(s["n_pass"].get<int>(), r.pass)
      << family << ": " << s["n_pass"] << "/" << s["n_run"] << " passed, README documents "
      << r.pass << "/" << r.n << "; failures: " << s["failures"].dump(1);
  std::ifstream md(dir + "/out/summary.md"), png(dir + "/out/summary.png");
  EXPECT_TRUE(md.good());
  EXPECT_TRUE(png.good());
  for (const auto& w : s["worst"])
    EXPECT_NE(w["command"].get<std::string>().find("ms-scenario"), std::string::npos);
  // Issue 14's benchmark: every run's CPU time by group reached the summary; the robots'
  // processes used some, and the groups never add up to more than the measured total.
  ASSERT_TRUE(s.contains("throughput")) << s.dump(1);
  const auto& t = s["throughput"];
  EXPECT_EQ(t["runs_with_cpu"].get<int>(), r.n);
  const auto& c = t["cpu_s_per_world"];
  EXPECT_GT(c["robots"].get<double>(), 0.0) << t.dump(1);
  EXPECT_GT(c["simulator"].get<double>(), 0.0) << t.dump(1);
  EXPECT_LE(t["cpu_groups_sum_s"].get<double>(), t["cpu_total_s"].get<double>() + 1e-6)
      << t.dump(1);
  const double share = t["cpu_share_outside_robots"].get<double>();
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
  EXPECT_GT(t["worlds_per_minute"].get<double>(), 0.0);
}

}  // namespace

TEST(CampaignCi, Intercept) {
  runFamily("intercept");
}
TEST(CampaignCi, UTrap) {
  runFamily("u_trap");
}
TEST(CampaignCi, Moving) {
  runFamily("moving");
}
TEST(CampaignCi, Diffdrive) {
  runFamily("diffdrive");
}
TEST(CampaignCi, Cart) {
  runFamily("cart");
}
TEST(CampaignCi, Dribble) {
  runFamily("dribble");
}
