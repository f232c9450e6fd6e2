#include "swarmsight/estimation/replay.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

namespace swarmsight::estimation {
namespace {

using nlohmann::json;

// The shared data sits beside the source tree (../shared); a git worktree
// elsewhere can point at it with SWARMSIGHT_SHARED_DIR.
const std::filesystem::path kSampleDir =
    (std::getenv("SWARMSIGHT_SHARED_DIR") ? std::filesystem::path(std::getenv("SWARMSIGHT_SHARED_DIR"))
                                          : std::filesystem::path(SWARMSIGHT_SOURCE_DIR) / ".." / "shared") /
    "data" / "replay";

ReplayResult run(const std::string& text, const YAML::Node& config = YAML::Node()) {
  std::istringstream in(text);
  return replay(in, config, "config test.yaml");
}

std::string error_of(const std::string& text) {
  const ReplayResult r = run(text);
  return r.error ? r.error->to_string() : "<no error>";
}

const std::string kOdo0 =
    R"({"type":"odometry","t":0.0,"drone":0,"position":[0,0,1],"orientation":[1,0,0,0]})";
const std::string kOdo1 =
    R"({"type":"odometry","t":0.0,"drone":1,"position":[2,0,1],"orientation":[1,0,0,0]})";

// The shared oracle implements issue 3's model: Σ|Δp| over raw samples, no
// VIO pose noise in S. This file sets exactly that (the default changed in
// issue 14; docs/algorithms_drift_filter.md, "Replay").
const std::filesystem::path kPerSampleConfig =
    std::filesystem::path(SWARMSIGHT_SOURCE_DIR) / "components" / "estimation" / "test" / "data" /
    "per_sample_propagation.yaml";

TEST(Replay, AgreesWithIndependentDenseFilterOnSampleTrace) {
  const auto trace_path = kSampleDir / "sample_trace.jsonl";
  const auto expected_path = kSampleDir / "expected_output.json";
  if (!std::filesystem::exists(trace_path) || !std::filesystem::exists(expected_path))
    GTEST_SKIP() << "sample trace not found at " << kSampleDir << " (shared data not mounted)";
  std::ifstream trace(trace_path);
  const ReplayResult r = replay(trace, YAML::LoadFile(kPerSampleConfig.string()), "per_sample_propagation.yaml");
  ASSERT_FALSE(r.error) << r.error->to_string();
  const json got = r.output->to_json();
  std::ifstream ef(expected_path);
  const json expected = json::parse(ef);

  EXPECT_EQ(got["drones"], expected["drones"]);
  EXPECT_EQ(got["updates_applied"], expected["updates_applied"]);
  EXPECT_EQ(got["updates_rejected"], expected["updates_rejected"]);
  ASSERT_EQ(got["drift"].size(), expected["drift"].size());
  for (std::size_t i = 0; i < got["drift"].size(); ++i)
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_NEAR(got["drift"][i][k].get<double>(), expected["drift"][i][k].get<double>(), 1e-9);
  ASSERT_EQ(got["covariance"].size(), expected["covariance"].size());
  for (std::size_t k = 0; k < got["covariance"].size(); ++k)
    EXPECT_NEAR(got["covariance"][k].get<double>(), expected["covariance"][k].get<double>(), 1e-9) << k;
}

TEST(Replay, DefaultModelOnSampleTraceKeepsTrueRelativeDriftsWithinThreeSigma) {
  // The default (smoothed distance, VIO pose noise in S) has no oracle; it
  // must still be consistent with the simulated truth of the sample.
  const auto trace_path = kSampleDir / "sample_trace.jsonl";
  const auto truth_path = kSampleDir / "true_drift.json";
  if (!std::filesystem::exists(trace_path) || !std::filesystem::exists(truth_path))
    GTEST_SKIP() << "sample trace not found at " << kSampleDir << " (shared data not mounted)";
  std::ifstream trace(trace_path);
  const ReplayResult r = replay(trace);
  ASSERT_FALSE(r.error) << r.error->to_string();
  std::ifstream tf(truth_path);
  const json truth = json::parse(tf)["true_drift_at_end"];
  const ReplayOutput& o = *r.output;
  ASSERT_EQ(o.drones, (std::vector<DroneId>{0, 1, 2, 3}));
  EXPECT_EQ(o.rejected_gate, 2u);  // the two gross outliers
  EXPECT_EQ(o.rejected_unknown_drone, 1u);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Eigen::Matrix3d C = o.covariance.block<3, 3>(3 * i, 3 * i) + o.covariance.block<3, 3>(3 * j, 3 * j) -
                                o.covariance.block<3, 3>(3 * i, 3 * j) - o.covariance.block<3, 3>(3 * j, 3 * i);
      for (int k = 0; k < 3; ++k) {
        const double est = o.drift[3 * j + k] - o.drift[3 * i + k];
        const double tru = truth[j][k].get<double>() - truth[i][k].get<double>();
        EXPECT_LE(std::abs(est - tru), 3.0 * std::sqrt(C(k, k))) << "pair " << i << "-" << j << " axis " << k;
      }
    }
}

// A generated 4-drone flight with known drifts (random walk per metre, as the
// filter's model assumes): VIO = true + drift. Detections of nearby drones
// every 0.5 s, in the observer's (yawing) body frame with noise.
struct GeneratedTrace {
  std::string text;
  std::vector<Eigen::Vector3d> true_drift;  // at the end
};

GeneratedTrace generate_trace(std::uint32_t seed, bool anonymous) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = 4;
  const double dt = 0.02;
  const double sigma_z = 0.05;  // [m] detection noise
  const Eigen::Vector3d q_d(0.004, 0.004, 0.001);
  std::vector<Eigen::Vector3d> drift(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> p_true(n);
  std::ostringstream out;
  out << R"({"type":"config","q_distance":[0.004,0.004,0.001],"q_time":[0,0,0],"gate_probability":0.999})"
      << "\n";
  auto pos = [](int i, double t) {
    // Four drones flying a slow loop in a line formation 2.5 m apart.
    return Eigen::Vector3d(3.0 * std::sin(0.2 * t), -3.75 + 2.5 * i + 0.5 * std::sin(0.3 * t + i), 1.0 + 0.2 * i);
  };
  auto yaw = [](int i, double t) { return 1.2 * std::sin(0.15 * t + i); };
  for (int step = 0; step <= 3000; ++step) {
    const double t = step * dt;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = pos(i, t);
      if (step > 0) {
        const double dist = (p - p_true[i]).norm();
        for (int k = 0; k < 3; ++k) drift[i][k] += std::sqrt(q_d[k] * dist) * gauss(rng);
      }
      p_true[i] = p;
      const Eigen::Vector3d p_vio = p + drift[i];
      const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw(i, t), Eigen::Vector3d::UnitZ()));
      out.precision(17);
      out << R"({"type":"odometry","t":)" << t << R"(,"drone":)" << i << R"(,"position":[)" << p_vio.x() << ","
          << p_vio.y() << "," << p_vio.z() << R"(],"orientation":[)" << q.w() << "," << q.x() << "," << q.y()
          << "," << q.z() << "]}\n";
    }
    if (step % 25 == 0 && step > 0) {
      const int i = (step / 25) % n;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw(i, t), Eigen::Vector3d::UnitZ()));
      for (int j : {i - 1, i + 1}) {
        if (j < 0 || j >= n) continue;
        const Eigen::Vector3d noise(sigma_z * gauss(rng), sigma_z * gauss(rng), sigma_z * gauss(rng));
        const Eigen::Vector3d z = q.conjugate() * (p_true[j] - p_true[i]) + noise;
        const double v = sigma_z * sigma_z;
        out << R"({"type":"detection","t":)" << t << R"(,"observer":)" << i;
        if (!anonymous) out << R"(,"target":)" << j;
        out << R"(,"position_body":[)" << z.x() << "," << z.y() << "," << z.z() << R"(],"covariance":[)" << v
            << ",0,0,0," << v << ",0,0,0," << v << "]}\n";
      }
    }
  }
  return {out.str(), drift};
}

void expect_relative_drifts_within_3_sigma(const ReplayOutput& o, const std::vector<Eigen::Vector3d>& truth) {
  ASSERT_EQ(o.drones, (std::vector<DroneId>{0, 1, 2, 3}));
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Eigen::Vector3d est = o.drift.segment<3>(3 * j) - o.drift.segment<3>(3 * i);
      const Eigen::Vector3d tru = truth[j] - truth[i];
      const Eigen::Matrix3d C = o.covariance.block<3, 3>(3 * i, 3 * i) + o.covariance.block<3, 3>(3 * j, 3 * j) -
                                o.covariance.block<3, 3>(3 * i, 3 * j) - o.covariance.block<3, 3>(3 * j, 3 * i);
      for (int k = 0; k < 3; ++k)
        EXPECT_LE(std::abs(est[k] - tru[k]), 3.0 * std::sqrt(C(k, k)))
            << "pair " << i << "-" << j << " axis " << k << ": est " << est[k] << " true " << tru[k];
      // The estimate must be informative: the relative uncertainty is far
      // below the size of the drift it corrects.
      EXPECT_LT(C.trace(), 0.05);
    }
}

TEST(Replay, RelativeDriftsConvergeToTrueOnGeneratedFourDroneTrace) {
  const GeneratedTrace g = generate_trace(2024, /*anonymous=*/false);
  const ReplayResult r = run(g.text);
  ASSERT_FALSE(r.error) << r.error->to_string();
  // 120 detection times, 1.5 neighbours each on average; none is an outlier.
  EXPECT_EQ(r.output->updates_applied, 180u);
  EXPECT_EQ(r.output->rejected_gate, 0u);
  double true_rel = 0.0;
  for (int i = 1; i < 4; ++i) true_rel = std::max(true_rel, (g.true_drift[i] - g.true_drift[0]).norm());
  EXPECT_GT(true_rel, 0.3) << "the generated drift is too small to test anything";
  expect_relative_drifts_within_3_sigma(*r.output, g.true_drift);
}

TEST(Replay, AssociatesAnonymousDetectionsOnGeneratedTrace) {
  const GeneratedTrace g = generate_trace(2024, /*anonymous=*/true);
  const ReplayResult r = run(g.text);
  ASSERT_FALSE(r.error) << r.error->to_string();
  // Neighbours 2.5 m apart, relative σ ~0.1 m: every detection finds its drone.
  EXPECT_EQ(r.output->updates_applied, 180u);
  EXPECT_EQ(r.output->rejected_unassociated, 0u);
  expect_relative_drifts_within_3_sigma(*r.output, g.true_drift);
}

TEST(Replay, CountsDetectionOfUnknownDrone) {
  const ReplayResult r =
      run(kOdo0 + "\n" + kOdo1 + "\n" +
          R"({"type":"detection","t":0.0,"observer":0,"target":9,"position_body":[2,0,0],"covariance":[0.01,0,0,0,0.01,0,0,0,0.01]})");
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->rejected_unknown_drone, 1u);
  EXPECT_EQ(r.output->drones, (std::vector<DroneId>{0, 1}));
}

TEST(Replay, CountsDetectionBeforeTargetsFirstOdometryAsUnknownDrone) {
  const ReplayResult r = run(
      kOdo0 + "\n" +
      R"({"type":"detection","t":0.0,"observer":0,"target":1,"position_body":[2,0,0],"covariance":[0.01,0,0,0,0.01,0,0,0,0.01]})" +
      "\n" + kOdo1);
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->rejected_unknown_drone, 1u);
  EXPECT_EQ(r.output->updates_applied, 0u);
}

TEST(Replay, CountsSelfObservationAsInvalid) {
  const ReplayResult r =
      run(kOdo0 + "\n" +
          R"({"type":"detection","t":0.0,"observer":0,"target":0,"position_body":[2,0,0],"covariance":[0.01,0,0,0,0.01,0,0,0,0.01]})");
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->rejected_invalid, 1u);
}

TEST(Replay, CountsUnassociableAnonymousDetection) {
  const ReplayResult r =
      run(kOdo0 + "\n" + kOdo1 + "\n" +
          R"({"type":"detection","t":0.0,"observer":0,"target":-1,"position_body":[0,9,0],"covariance":[0.01,0,0,0,0.01,0,0,0,0.01]})");
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->rejected_unassociated, 1u);
}

TEST(Replay, PrintsOutputKeysOfTheIssue) {
  const ReplayResult r = run(kOdo0);
  ASSERT_TRUE(r.output);
  const json j = r.output->to_json();
  EXPECT_EQ(j.dump(),
            R"({"covariance":[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0],"drift":[[0.0,0.0,0.0]],"drones":[0],)"
            R"("updates_applied":0,"updates_rejected":{"gate":0,"invalid":0,"unassociated":0,"unknown_drone":0}})");
}

TEST(Replay, ConfigLineOverridesConfigFile) {
  const YAML::Node file = YAML::Load("{initial_variance: 0.5, gate_probability: 0.9}");
  const ReplayResult r = run(R"({"type":"config","initial_variance":0.25})" "\n" + kOdo0, file);
  ASSERT_TRUE(r.output) << r.error->to_string();
  EXPECT_EQ(r.output->covariance(0, 0), 0.25);
}

TEST(Replay, UsesConfigFileWithoutConfigLine) {
  const ReplayResult r = run(kOdo0, YAML::Load("{initial_variance: 0.5}"));
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->covariance(0, 0), 0.5);
}

TEST(Replay, RejectsUnknownKeyInConfigFile) {
  const ReplayResult r = run(kOdo0, YAML::Load("{q_dist: [1, 1, 1]}"));
  ASSERT_TRUE(r.error);
  EXPECT_NE(r.error->to_string().find("config test.yaml: unknown parameter 'q_dist'"), std::string::npos)
      << r.error->to_string();
}

TEST(Replay, RejectsBadValueInConfigLineNamingLineOne) {
  EXPECT_EQ(error_of(R"({"type":"config","gate_probability":2})" "\n" + kOdo0),
            "line 1: config test.yaml + trace config line: parameter 'gate_probability' = 2 violates rule: in (0, 1)");
}

TEST(Replay, RejectsConfigLineThatIsNotFirst) {
  EXPECT_EQ(error_of(kOdo0 + "\n" + R"({"type":"config","gate_probability":0.9})"),
            "line 2: a config line is only allowed as the first line");
}

TEST(Replay, RejectsInvalidJsonNamingTheLine) {
  const std::string e = error_of(kOdo0 + "\n{\"type\": \"odometry\", \n");
  EXPECT_EQ(e.rfind("line 2: not valid JSON", 0), 0u) << e;
}

TEST(Replay, RejectsOdometryWithShortPosition) {
  EXPECT_EQ(error_of(R"({"type":"odometry","t":0.0,"drone":0,"position":[0,0],"orientation":[1,0,0,0]})"),
            "line 1: odometry: 'position' must be an array of 3 numbers, got [0,0]");
}

TEST(Replay, RejectsDetectionWithoutCovariance) {
  EXPECT_EQ(error_of(kOdo0 + "\n" + R"({"type":"detection","t":0.0,"observer":0,"position_body":[1,0,0]})"),
            "line 2: detection: missing 'covariance'");
}

TEST(Replay, RejectsNegativeDroneId) {
  EXPECT_EQ(error_of(R"({"type":"odometry","t":0.0,"drone":-3,"position":[0,0,0],"orientation":[1,0,0,0]})"),
            "line 1: odometry: 'drone' must be a drone id (integer >= 0), got -3");
}

TEST(Replay, RejectsUnknownLineType) {
  EXPECT_EQ(error_of(R"({"type":"imu","t":0.0})"), "line 1: unknown type 'imu' (expected odometry or detection)");
}

TEST(Replay, RejectsStringTime) {
  EXPECT_EQ(error_of(R"({"type":"odometry","t":"0","drone":0,"position":[0,0,0],"orientation":[1,0,0,0]})"),
            "line 1: odometry: 't' must be a number, got \"0\"");
}

TEST(Replay, LateDetectionUsesOdometryAtOrBeforeItsTime) {
  // Drone 1 is at x = 2 until t = 1, then jumps to x = 7. A detection stamped
  // 0.5 but listed after the jump must use x = 2: residual 0 ⇒ applied, and
  // with zero residual the drift stays 0.
  const std::string trace =
      R"({"type":"config","initial_variance":0.01})" "\n" + kOdo0 + "\n" + kOdo1 + "\n" +
      R"({"type":"odometry","t":1.0,"drone":1,"position":[7,0,1],"orientation":[1,0,0,0]})" "\n" +
      R"({"type":"detection","t":0.5,"observer":0,"target":1,"position_body":[2,0,0],"covariance":[0.01,0,0,0,0.01,0,0,0,0.01]})";
  const ReplayResult r = run(trace);
  ASSERT_TRUE(r.output) << r.error->to_string();
  EXPECT_EQ(r.output->updates_applied, 1u);
  EXPECT_LT(r.output->drift.norm(), 1e-12);
}

TEST(Replay, SkipsBlankLines) {
  const ReplayResult r = run("\n" + kOdo0 + "\n\n" + kOdo1 + "\n");
  ASSERT_TRUE(r.output);
  EXPECT_EQ(r.output->drones.size(), 2u);
}

// Issue 17: a line of deeply nested JSON overflowed the stack (SIGSEGV) in
// the recursive dump() of the error message; it is refused before parsing.
TEST(Replay, RejectsDeeplyNestedLineNamingTheLine) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  EXPECT_EQ(error_of(kOdo0 + "\n" + deep),
            "line 2: JSON nested deeper than 32 levels (a trace line needs 2): refused before parsing");
}

TEST(Replay, RejectsDeeplyNestedValueInsideAnOdometryLine) {
  const std::string line = R"({"type":"odometry","t":0.0,"drone":0,"position":)" + std::string(100000, '[') +
                           std::string(100000, ']') + R"(,"orientation":[1,0,0,0]})";
  EXPECT_EQ(error_of(line),
            "line 1: JSON nested deeper than 32 levels (a trace line needs 2): refused before parsing");
}

TEST(Replay, RejectsDeeplyNestedConfigLine) {
  // The config line's arrays go through a recursive JSON -> YAML conversion.
  const std::string line = R"({"type":"config","q_time":)" + std::string(50000, '[') + std::string(50000, ']') + "}";
  EXPECT_EQ(error_of(line),
            "line 1: JSON nested deeper than 32 levels (a trace line needs 2): refused before parsing");
}

TEST(Replay, UnclosedBracketsAreRefusedWithoutParsing) {
  EXPECT_EQ(error_of(std::string(1000000, '{')),
            "line 1: JSON nested deeper than 32 levels (a trace line needs 2): refused before parsing");
}

TEST(Replay, BracketsInsideStringsDoNotCountAsNesting) {
  // An extra key (ignored) whose string is full of brackets and escaped quotes.
  const std::string odo = R"({"type":"odometry","t":0.0,"drone":0,"note":")" + std::string(1000, '[') +
                          R"(\"{{{\\","position":[0,0,1],"orientation":[1,0,0,0]})";
  const ReplayResult r = run(odo);
  ASSERT_TRUE(r.output) << r.error->to_string();
  EXPECT_EQ(r.output->drones.size(), 1u);
}

TEST(Replay, NestingAtTheLimitIsParsed) {
  // 32 levels: parsed, then refused for what it is (not an object), its text cut short.
  const std::string e = error_of(std::string(32, '[') + std::string(32, ']'));
  EXPECT_EQ(e, "line 1: expected a JSON object, got " + std::string(32, '[') + std::string(32, ']'));
}

TEST(Replay, LongValuesInErrorsAreCut) {
  std::string arr = "[";
  for (int k = 0; k < 10000; ++k) arr += (k ? ",1" : "1");
  arr += "]";
  const std::string e =
      error_of(R"({"type":"odometry","t":0.0,"drone":0,"position":)" + arr + R"(,"orientation":[1,0,0,0]})");
  std::string cut = "[";  // the first 77 characters of the value's text, then "..."
  for (int k = 0; k < 38; ++k) cut += "1,";
  EXPECT_EQ(e, "line 1: odometry: 'position' must be an array of 3 numbers, got " + cut + "...");
}

}  // namespace
}  // namespace swarmsight::estimation
