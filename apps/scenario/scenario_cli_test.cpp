#include "scenario_cli.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

int run(std::vector<std::string> args) {
  args.insert(args.begin(), "swarmsight scenario");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return scenario_main(static_cast<int>(args.size()), argv.data());
}

TEST(ScenarioCli, ChecksEveryShippedScenario) {
  ::testing::internal::CaptureStdout();
  const int rc = run({"check", testing::scenario_path("line4"), testing::scenario_path("line4_wide"),
                      testing::scenario_path("x5"), testing::scenario_path("swarm100")});
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  EXPECT_THAT(out, HasSubstr("'swarm100', 100 drones, grid formation"));
}

TEST(ScenarioCli, BadScenarioExitsWithTwoAndNamesFileAndKey) {
  const std::string path = testing::out_dir("cli") + "/bad.yaml";
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << "name: bad\nflight:\n  sped: 1.0\n";
  ::testing::internal::CaptureStderr();
  const int rc = run({"check", path});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_THAT(err, HasSubstr(path));
  EXPECT_THAT(err, HasSubstr("unknown parameter 'sped'"));
}

TEST(ScenarioCli, FliesAShortVioFlightAndWritesTheReport) {
  const std::string dir = testing::out_dir("cli") + "/fly";
  fs::remove_all(dir);
  ::testing::internal::CaptureStdout();
  const int rc = run({"fly", testing::scenario_path("line4"), "--distance", "10", "--seed", "3", "--out", dir});
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0);
  std::ifstream in(dir + "/report.json");
  std::stringstream text;
  text << in.rdbuf();
  const auto j = nlohmann::json::parse(text.str());
  EXPECT_EQ(j["seed"], 3);
  EXPECT_GE(j["distance_m"].get<double>(), 10.0);
  EXPECT_TRUE(j["modes"].contains("vio"));
}

TEST(ScenarioCli, MissingSubcommandIsAUsageError) {
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const int rc = run({});
  ::testing::internal::GetCapturedStdout();
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
}

}  // namespace
}  // namespace swarmsight::sim
