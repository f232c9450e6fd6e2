#include "swarmsight/perception/truth_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_sim_params.hpp"

namespace swarmsight::perception {
namespace {

DroneTruth truth(int id, double t, Eigen::Vector3d p = Eigen::Vector3d::Zero(),
                 Eigen::Vector3d v = Eigen::Vector3d::Zero()) {
  DroneTruth s;
  s.id = id;
  s.t = t;
  s.p_WB = p;
  s.v_WB = v;
  return s;
}

TEST(TruthTable, KeepsTheLatestSamplePerDroneAndNormalisesTheQuaternion) {
  TruthTable sut(3);
  DroneTruth s = truth(1, 2.0, {1, 2, 3});
  s.q_WB = Eigen::Quaterniond(1.1, 0.0, 0.0, 0.0);
  ASSERT_EQ(sut.update(s), TruthError::kOk);
  ASSERT_EQ(sut.update(truth(1, 2.5, {4, 5, 6})), TruthError::kOk);
  ASSERT_NE(sut.latest(1), nullptr);
  EXPECT_EQ(sut.latest(1)->t, 2.5);
  EXPECT_EQ(sut.latest(1)->p_WB, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(sut.latest(0), nullptr);
  sut.update(s);  // older: refused
  EXPECT_NEAR(sut.latest(1)->q_WB.norm(), 1.0, 1e-12);
}

TEST(TruthTable, RefusesBadSamplesWithTheirReason) {
  TruthTable sut(2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sut.update(truth(0, nan)), TruthError::kNonFinite);
  EXPECT_EQ(sut.update(truth(0, 1.0, {nan, 0, 0})), TruthError::kNonFinite);
  EXPECT_EQ(sut.update(truth(0, 1.0, {0, 0, 0}, {0, std::numeric_limits<double>::infinity(), 0})),
            TruthError::kNonFinite);
  DroneTruth zero_q = truth(0, 1.0);
  zero_q.q_WB = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(sut.update(zero_q), TruthError::kBadOrientation);
  EXPECT_EQ(sut.update(truth(2, 1.0)), TruthError::kUnknownDrone);
  EXPECT_EQ(sut.update(truth(-1, 1.0)), TruthError::kUnknownDrone);
  ASSERT_EQ(sut.update(truth(1, 1.0)), TruthError::kOk);
  EXPECT_EQ(sut.update(truth(1, 0.5)), TruthError::kOutOfOrder);
  EXPECT_EQ(sut.size(), 1u);
  EXPECT_STREQ(to_string(TruthError::kNonFinite), "nan_truth");
  EXPECT_STREQ(to_string(TruthError::kUnknownDrone), "unknown_drone");
  EXPECT_STREQ(to_string(TruthError::kOutOfOrder), "out_of_order_truth");
  EXPECT_STREQ(to_string(TruthError::kBadOrientation), "bad_orientation");
}

TEST(TruthTable, WithoutADroneCountEveryNonNegativeIdIsKnown) {
  TruthTable sut(0);
  EXPECT_EQ(sut.update(truth(4711, 1.0)), TruthError::kOk);
}

TEST(TruthTable, OtherDronesAreMovedToTheFrameTimeAndStaleOnesLeftOut) {
  TruthTable sut(4);
  sut.update(truth(0, 10.0, {0, 0, 1.5}));
  sut.update(truth(1, 9.98, {2, 0, 1.5}, {1.0, 0.5, 0.0}));  // 20 ms older, moving
  sut.update(truth(2, 9.0, {3, 0, 1.5}));                    // 1 s old
  std::vector<DroneShape> out;
  const int stale = sut.drones_at(10.0, 0.2, 0, {0.15, 0.15, 0.05}, out);
  EXPECT_EQ(stale, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_TRUE(out[0].p_WD.isApprox(Eigen::Vector3d(2.02, 0.01, 1.5), 1e-12)) << out[0].p_WD.transpose();
  EXPECT_EQ(out[0].semi_axes, Eigen::Vector3d(0.15, 0.15, 0.05));
}

TEST(CameraSimComponentParams, NoiseSeedIsItsOwnKeyAndSeedIsTheForestSeed) {
  const auto p = params::load<CameraSimComponentParams>(
      YAML::Load("{drone: 2, seed: 7, noise_seed: 5, rate_hz: 10, width: 320, height: 240, encoding: 32FC1}"), "test");
  EXPECT_EQ(p.drone, 2);
  EXPECT_EQ(p.seed, 7);
  EXPECT_EQ(p.sim.seed, 5);
  EXPECT_EQ(p.sim.rate_hz, 10.0);
  EXPECT_EQ(p.sim.camera.width, 320);
  EXPECT_EQ(p.renderer_params().seed, 5);
  const auto d = params::load<CameraSimComponentParams>(YAML::Load("{drone: 3}"), "test");
  EXPECT_EQ(d.renderer_params().seed, 1003) << "noise seed 0 derives one per drone";
  EXPECT_EQ(d.encoding, "16UC1");
  EXPECT_EQ(d.sim.rate_hz, 15.0);
}

TEST(CameraSimComponentParams, RejectsAnUnknownEncodingNamingTheKey) {
  try {
    params::load<CameraSimComponentParams>(YAML::Load("{encoding: 8UC1}"), "component 'camera_sim'");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("'encoding' = 8UC1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarmsight::perception
