#include "swarmsight/estimation/drift_filter.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "swarmsight/common/chi2.hpp"
#include "swarmsight/common/params.hpp"
#include "test_support.hpp"

namespace swarmsight::estimation {
namespace {

using test::max_abs_diff;
using test::TwinDriver;
using test::yaw_quaternion;

constexpr double kTol = 1e-9;

DriftFilterParams default_params() { return DriftFilterParams{}; }

// A consistent measurement of j by i (zero residual, identity orientation).
RelativeMeasurement measurement(DroneId i, DroneId j, const DriftFilter& f) {
  RelativeMeasurement m;
  m.observer = i;
  m.target = j;
  m.p_WO_vio = Eigen::Vector3d(0, 0, 1);
  m.p_WT_vio = Eigen::Vector3d(2, 0, 1);
  m.p_OT_O = (m.p_WT_vio - m.p_WO_vio) - (*f.drift(j) - *f.drift(i));
  m.N_O = 0.01 * Eigen::Matrix3d::Identity();
  return m;
}

// Three drones that have flown 10 m each (variance grown), no updates yet.
DriftFilter three_moved_drones() {
  DriftFilter f(default_params());
  for (DroneId id = 0; id < 3; ++id) {
    f.add_drone(id, 0.0);
    f.propagate(id, 0.0, Eigen::Vector3d::Zero());
    f.propagate(id, 1.0, Eigen::Vector3d(10, 0, 0));
  }
  return f;
}

TEST(DriftFilter, MatchesDenseReferenceOnRandomTrace) {
  TwinDriver d(default_params(), 42);
  for (DroneId id = 0; id < 6; ++id) d.add(id, 0.01 * id);
  for (int step = 0; step < 400; ++step) {
    const auto i = static_cast<DroneId>(step % 6);
    d.odometry(i);
    if (step % 3 == 0) {
      const auto j = static_cast<DroneId>((step / 3 + 1 + step % 5) % 6);
      if (j != i) d.detect(i, j, /*outlier=*/step % 37 == 0);
    }
    ASSERT_LT(max_abs_diff(d.sut.state(), d.ref.state()), kTol) << "step " << step;
    ASSERT_LT(max_abs_diff(d.sut.covariance(), d.ref.covariance()), kTol) << "step " << step;
  }
  EXPECT_GT(d.sut.counters().updates_applied, 100u);
  EXPECT_GT(d.sut.counters().updates_gated, 0u);
}

TEST(DriftFilter, KeepsCovarianceSymmetricAndPsdAfterHundredThousandUpdates) {
  TwinDriver d(default_params(), 7);
  for (DroneId id = 0; id < 4; ++id) d.add(id, 0.0);
  DriftFilter& sut = d.sut;
  std::mt19937 rng(3);
  std::uniform_int_distribution<DroneId> pick(0, 3);
  RelativeMeasurement m;
  for (int k = 0; k < 100000; ++k) {
    const DroneId i = pick(rng);
    const DroneId j = (i + 1 + pick(rng) % 3) % 4;
    sut.propagate(i, 1e-3 * (k + 1), Eigen::Vector3d(0.01 * k, 0.0, 1.0));
    m = measurement(i, j, sut);
    m.q_WO_vio = yaw_quaternion(0.001 * k);
    m.p_OT_O = m.q_WO_vio.conjugate() * m.p_OT_O;
    m.N_O = Eigen::Matrix3d(Eigen::Vector3d(1e-4, 1e-2, 1e-6).asDiagonal());  // badly conditioned
    ASSERT_EQ(sut.update(m).outcome, UpdateOutcome::kApplied) << k;
  }
  const Eigen::MatrixXd P = sut.covariance();
  EXPECT_EQ(max_abs_diff(P, P.transpose()), 0.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff());
  EXPECT_GE(P.diagonal().minCoeff(), 0.0);
}

TEST(DriftFilter, GatesOutlierAndLeavesStateUnchanged) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.p_OT_O += Eigen::Vector3d(20, 0, 0);  // 20 m off; σ of S is ~0.2 m
  const Eigen::MatrixXd P_before = sut.covariance();

  const UpdateResult res = sut.update(m);

  EXPECT_EQ(res.outcome, UpdateOutcome::kGated);
  EXPECT_GT(res.mahalanobis_sq, chi2_quantile(0.999, 3));
  EXPECT_EQ(sut.state().norm(), 0.0);
  EXPECT_EQ(max_abs_diff(sut.covariance(), P_before), 0.0);
  EXPECT_EQ(sut.counters().updates_gated, 1u);
  EXPECT_EQ(sut.counters().updates_applied, 0u);
}

TEST(DriftFilter, InnovationAgreesWithUpdateMahalanobisDistance) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(2, 0, sut);
  m.q_WO_vio = yaw_quaternion(0.7);
  m.p_OT_O = Eigen::Vector3d(0.3, -1.2, 0.1);
  const auto inn = sut.innovation(m);
  ASSERT_TRUE(inn.has_value());
  const double expected = inn->r.dot(inn->S.inverse() * inn->r);

  const UpdateResult res = sut.update(m);

  EXPECT_NEAR(res.mahalanobis_sq, expected, 1e-9 * expected);
  m.target = 2;
  EXPECT_FALSE(sut.innovation(m).has_value());
}

TEST(DriftFilter, GateThresholdIsChiSquareQuantileOfGateProbability) {
  DriftFilterParams p;
  p.gate_probability = 0.999;
  EXPECT_NEAR(DriftFilter(p).gate_threshold(), 16.266, 1e-3);
}

TEST(DriftFilter, RejectsMeasurementWithNaN) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.p_OT_O.x() = std::numeric_limits<double>::quiet_NaN();

  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
  EXPECT_EQ(sut.counters().updates_invalid, 1u);
  EXPECT_TRUE(sut.state().allFinite());
  EXPECT_TRUE(sut.covariance().allFinite());
}

TEST(DriftFilter, RejectsInfiniteObserverPosition) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.p_WO_vio.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
}

TEST(DriftFilter, RejectsNonPsdMeasurementCovariance) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.N_O = Eigen::Vector3d(0.01, -0.5, 0.01).asDiagonal();
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
}

TEST(DriftFilter, RejectsNonSymmetricMeasurementCovariance) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.N_O(0, 1) = 0.005;
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
}

TEST(DriftFilter, RejectsZeroQuaternion) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.q_WO_vio = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
}

TEST(DriftFilter, RejectsUnknownDrone) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.target = 9;
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kUnknownDrone);
  EXPECT_EQ(sut.counters().updates_unknown_drone, 1u);
}

TEST(DriftFilter, RejectsObservationOfItself) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.target = 0;
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kSameDrone);
  EXPECT_EQ(sut.counters().updates_same_drone, 1u);
}

TEST(DriftFilter, RejectsUpdateWhenInnovationCovarianceIsSingular) {
  DriftFilter sut(default_params());
  sut.add_drone(0, 0.0);
  sut.add_drone(1, 0.0);
  RelativeMeasurement m = measurement(0, 1, sut);
  m.N_O.setZero();  // P = 0 and N = 0: S = 0
  EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid);
}

TEST(DriftFilter, FirstOdometryAddsNoProcessNoise) {
  DriftFilter sut(default_params());
  sut.add_drone(5, 0.0);
  EXPECT_EQ(sut.propagate(5, 10.0, Eigen::Vector3d(1, 2, 3)), PropagateOutcome::kFirstOdometry);
  EXPECT_EQ(sut.drift_covariance(5)->norm(), 0.0);
}

TEST(DriftFilter, PropagationAddsDistanceAndTimeVariance) {
  DriftFilterParams p;
  p.q_distance = {0.004, 0.003, 0.001};
  p.q_time = {1e-3, 2e-3, 3e-3};
  DriftFilter sut(p);
  sut.add_drone(5, 0.0);
  sut.propagate(5, 10.0, Eigen::Vector3d(0, 0, 0));

  EXPECT_EQ(sut.propagate(5, 12.0, Eigen::Vector3d(3, 4, 0)), PropagateOutcome::kApplied);

  // |Δp| = 5 m, Δt = 2 s.
  const Eigen::Matrix3d expected = Eigen::Vector3d(0.004 * 5 + 1e-3 * 2, 0.003 * 5 + 2e-3 * 2,
                                                   0.001 * 5 + 3e-3 * 2).asDiagonal();
  EXPECT_LT(max_abs_diff(*sut.drift_covariance(5), expected), 1e-15);
}

TEST(DriftFilter, RejectsNonIncreasingOdometryTime) {
  DriftFilter sut(default_params());
  sut.add_drone(1, 0.0);
  sut.propagate(1, 1.0, Eigen::Vector3d::Zero());
  EXPECT_EQ(sut.propagate(1, 1.0, Eigen::Vector3d(5, 0, 0)), PropagateOutcome::kNonIncreasingTime);
  EXPECT_EQ(sut.propagate(1, 0.5, Eigen::Vector3d(5, 0, 0)), PropagateOutcome::kNonIncreasingTime);
  EXPECT_EQ(sut.counters().propagations_non_increasing_time, 2u);
  EXPECT_EQ(sut.drift_covariance(1)->norm(), 0.0);
  EXPECT_EQ(sut.last_odometry(1)->t, 1.0);
}

TEST(DriftFilter, RejectsOdometryWithNaN) {
  DriftFilter sut(default_params());
  sut.add_drone(1, 0.0);
  sut.propagate(1, 1.0, Eigen::Vector3d::Zero());
  EXPECT_EQ(sut.propagate(1, 2.0, Eigen::Vector3d(std::nan(""), 0, 0)), PropagateOutcome::kInvalid);
  EXPECT_EQ(sut.propagate(1, std::nan(""), Eigen::Vector3d::Zero()), PropagateOutcome::kInvalid);
  EXPECT_EQ(sut.counters().propagations_invalid, 2u);
  EXPECT_EQ(sut.drift_covariance(1)->norm(), 0.0);
}

TEST(DriftFilter, RejectsAFiniteOdometryStepThatWouldMakeTheCovarianceInfinite) {
  // Found by tests/fuzz/leader_fusion_fuzz.cpp: positions are finite but
  // |Δp| overflows (a peer's DroneState at 1e300 m), so P_ii became inf and
  // the next update NaN.
  DriftFilter sut(default_params());
  sut.add_drone(1, 0.0);
  sut.propagate(1, 1.0, Eigen::Vector3d(-1e300, -1e300, -1e300));
  EXPECT_EQ(sut.propagate(1, 2.0, Eigen::Vector3d(1e300, 1e300, 1e300)), PropagateOutcome::kInvalid);
  // Δp = 0, Δt ~ 1e308: Q = q_time·Δt ~ 1e303 is huge but finite, so applied.
  EXPECT_EQ(sut.propagate(1, 1e308, Eigen::Vector3d(-1e300, -1e300, -1e300)), PropagateOutcome::kApplied);
  EXPECT_EQ(sut.counters().propagations_invalid, 1u);
  EXPECT_TRUE(sut.covariance().allFinite());
  EXPECT_TRUE(sut.state().allFinite());
}

TEST(DriftFilter, RejectsOdometryOfUnknownDrone) {
  DriftFilter sut(default_params());
  EXPECT_EQ(sut.propagate(3, 1.0, Eigen::Vector3d::Zero()), PropagateOutcome::kUnknownDrone);
  EXPECT_EQ(sut.counters().propagations_unknown_drone, 1u);
}

TEST(DriftFilter, RefusesDuplicateOrNegativeVarianceJoin) {
  DriftFilter sut(default_params());
  EXPECT_TRUE(sut.add_drone(1, 0.0));
  EXPECT_FALSE(sut.add_drone(1, 0.0));
  EXPECT_FALSE(sut.add_drone(2, -1.0));
  EXPECT_FALSE(sut.add_drone(3, std::nan("")));
  EXPECT_EQ(sut.size(), 1u);
}

TEST(DriftFilter, MatchesDenseReferenceAcrossJoinAndLeave) {
  TwinDriver d(default_params(), 11);
  for (DroneId id : {10u, 20u, 30u}) d.add(id, 0.0);
  for (int step = 0; step < 60; ++step) {
    if (step == 20) d.add(40, 0.25);  // joins mid-run
    if (step == 40) d.remove(20);     // leaves: marginalised out
    std::vector<DroneId> ids = d.sut.drone_ids();
    const DroneId i = ids[static_cast<std::size_t>(step) % ids.size()];
    const DroneId j = ids[static_cast<std::size_t>(step + 1) % ids.size()];
    d.odometry(i);
    d.detect(i, j);
    ASSERT_LT(max_abs_diff(d.sut.state(), d.ref.state()), kTol) << step;
    ASSERT_LT(max_abs_diff(d.sut.covariance(), d.ref.covariance()), kTol) << step;
  }
  EXPECT_EQ(d.sut.drone_ids(), (std::vector<DroneId>{10, 30, 40}));
}

TEST(DriftFilter, JoiningDroneHasZeroDriftAndNoCrossCovariance) {
  DriftFilter sut = three_moved_drones();
  sut.update(measurement(0, 1, sut));

  ASSERT_TRUE(sut.add_drone(7, 0.3));

  EXPECT_EQ(sut.drift(7)->norm(), 0.0);
  EXPECT_LT(max_abs_diff(*sut.drift_covariance(7), 0.3 * Eigen::Matrix3d::Identity()), 1e-15);
  for (DroneId other = 0; other < 3; ++other) EXPECT_EQ(sut.cross_covariance(other, 7)->norm(), 0.0);
}

TEST(DriftFilter, RemovingDroneKeepsMarginalOfTheOthers) {
  DriftFilter sut = three_moved_drones();
  RelativeMeasurement m = measurement(0, 1, sut);
  m.p_OT_O += Eigen::Vector3d(0.3, -0.1, 0.05);
  sut.update(m);
  sut.update(measurement(1, 2, sut));
  const Eigen::MatrixXd P = sut.covariance();
  const Eigen::VectorXd x = sut.state();

  ASSERT_TRUE(sut.remove_drone(1));

  std::vector<Eigen::Index> keep{0, 1, 2, 6, 7, 8};
  EXPECT_EQ(max_abs_diff(sut.covariance(), P(keep, keep)), 0.0);
  EXPECT_EQ(max_abs_diff(sut.state(), x(keep)), 0.0);
  EXPECT_EQ(sut.drone_ids(), (std::vector<DroneId>{0, 2}));
  EXPECT_FALSE(sut.remove_drone(1));
}

TEST(DriftFilter, CorrectsDroneNotInObservationThroughCorrelation) {
  DriftFilter sut = three_moved_drones();
  // 0 sees 1: their drifts become correlated.
  sut.update(measurement(0, 1, sut));
  const Eigen::Vector3d d0_before = *sut.drift(0);
  // 1 sees 2 with a 0.4 m disagreement: 0 is not in this observation.
  RelativeMeasurement m = measurement(1, 2, sut);
  m.p_OT_O += Eigen::Vector3d(0.4, 0.0, 0.0);

  ASSERT_EQ(sut.update(m).outcome, UpdateOutcome::kApplied);

  const Eigen::Vector3d d0 = *sut.drift(0);
  EXPECT_GT(std::abs(d0.x() - d0_before.x()), 0.01);
  // Corrected through the correlation: 0 moves with 1 (same sign in x).
  EXPECT_GT(d0.x() * sut.drift(1)->x(), 0.0);
  EXPECT_LT((*sut.corrected_position(0, Eigen::Vector3d(1, 2, 3)) - (Eigen::Vector3d(1, 2, 3) - d0)).norm(),
            1e-15);
}

TEST(DriftFilter, RelativeCovarianceIsCovarianceOfDriftDifference) {
  TwinDriver d(default_params(), 5);
  for (DroneId id = 0; id < 3; ++id) d.add(id, 0.1);
  for (int k = 0; k < 10; ++k) {
    d.odometry(static_cast<DroneId>(k % 3));
    d.detect(static_cast<DroneId>(k % 3), static_cast<DroneId>((k + 1) % 3));
  }
  const Eigen::MatrixXd P = d.sut.covariance();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 9);
  H.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
  H.block<3, 3>(0, 6) = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d expected = H * P * H.transpose();

  EXPECT_LT(max_abs_diff(*d.sut.relative_covariance(0, 2), expected), 1e-15);
  EXPECT_NEAR(*d.sut.relative_trace(0, 2), expected.trace(), 1e-15);
  EXPECT_LT(max_abs_diff(*d.sut.cross_covariance(0, 2), P.block<3, 3>(0, 6)), 1e-15);
  EXPECT_FALSE(d.sut.relative_covariance(0, 99).has_value());
}

TEST(DriftFilter, ListsDronesInInsertionOrder) {
  DriftFilter sut(default_params());
  for (DroneId id : {7u, 3u, 11u}) sut.add_drone(id, 0.0);
  EXPECT_EQ(sut.drone_ids(), (std::vector<DroneId>{7, 3, 11}));
  EXPECT_EQ(*sut.index_of(11), 2u);
  EXPECT_FALSE(sut.drift(4).has_value());
}

TEST(DriftFilter, SnapshotRoundTripResumesIdentically) {
  TwinDriver d(default_params(), 99);
  for (DroneId id = 0; id < 5; ++id) d.add(id, 0.01);
  for (int k = 0; k < 50; ++k) {
    d.odometry(static_cast<DroneId>(k % 5));
    d.detect(static_cast<DroneId>(k % 5), static_cast<DroneId>((k + 2) % 5), k % 17 == 0);
  }
  DriftFilter resumed(default_params());
  ASSERT_TRUE(resumed.import_snapshot(d.sut.export_snapshot()).ok());
  EXPECT_EQ(resumed.counters(), d.sut.counters());

  // Both filters get the same further data.
  RelativeMeasurement m = measurement(1, 3, d.sut);
  m.p_OT_O += Eigen::Vector3d(0.1, 0.2, 0.0);
  const auto t_next = d.sut.last_odometry(1)->t + 0.1;
  for (DriftFilter* f : {&d.sut, &resumed}) {
    EXPECT_EQ(f->propagate(1, t_next, Eigen::Vector3d(3, 3, 3)), PropagateOutcome::kApplied);
    EXPECT_EQ(f->update(m).outcome, UpdateOutcome::kApplied);
  }
  EXPECT_EQ(max_abs_diff(resumed.state(), d.sut.state()), 0.0);
  EXPECT_EQ(max_abs_diff(resumed.covariance(), d.sut.covariance()), 0.0);
  EXPECT_EQ(resumed.drone_ids(), d.sut.drone_ids());
  EXPECT_EQ(resumed.counters(), d.sut.counters());
}

class DriftFilterSnapshotImport : public ::testing::Test {
 protected:
  void SetUp() override {
    sut.add_drone(1, 0.5);
    sut.add_drone(2, 0.5);
    good = sut.export_snapshot();
  }
  DriftFilter sut{DriftFilterParams{}};
  DriftFilterSnapshot good;
};

TEST_F(DriftFilterSnapshotImport, RefusesWrongCovarianceSize) {
  DriftFilterSnapshot s = good;
  s.covariance_upper.pop_back();
  const Status st = sut.import_snapshot(s);
  EXPECT_EQ(st.error, "filter snapshot refused: covariance_upper has 20 numbers, expected 3n(3n+1)/2 = 21");
}

TEST_F(DriftFilterSnapshotImport, RefusesNaNDrift) {
  DriftFilterSnapshot s = good;
  s.drift[4] = std::nan("");
  EXPECT_EQ(sut.import_snapshot(s).error, "filter snapshot refused: drift[4] is not finite");
}

TEST_F(DriftFilterSnapshotImport, RefusesDuplicateDroneId) {
  DriftFilterSnapshot s = good;
  s.drone_ids[1] = 1;
  EXPECT_EQ(sut.import_snapshot(s).error, "filter snapshot refused: drone id 1 appears twice");
}

TEST_F(DriftFilterSnapshotImport, RefusesNegativeVariance) {
  DriftFilterSnapshot s = good;
  s.covariance_upper[0] = -0.1;
  EXPECT_EQ(sut.import_snapshot(s).error, "filter snapshot refused: covariance diagonal 0 is negative");
}

TEST_F(DriftFilterSnapshotImport, RefusesCovarianceThatIsNotPsd) {
  DriftFilterSnapshot s = good;
  s.covariance_upper[1] = 0.9;  // P(0,1) > sqrt(0.5 * 0.5)
  const Status st = sut.import_snapshot(s);
  EXPECT_NE(st.error.find("not positive semi-definite"), std::string::npos) << st.error;
}

TEST_F(DriftFilterSnapshotImport, RefusesWrongLastOdometryCount) {
  DriftFilterSnapshot s = good;
  s.last_odometry.pop_back();
  EXPECT_EQ(sut.import_snapshot(s).error, "filter snapshot refused: last_odometry has 1 entries, expected 2");
}

TEST_F(DriftFilterSnapshotImport, LeavesFilterUnchangedWhenRefused) {
  DriftFilterSnapshot s = good;
  s.drone_ids = {5, 6, 7};
  ASSERT_FALSE(sut.import_snapshot(s).ok());
  EXPECT_EQ(sut.drone_ids(), (std::vector<DroneId>{1, 2}));
}

TEST(DriftFilterParams, LoadRejectsUnknownKeyAndBadGate) {
  EXPECT_THROW(
      {
        try {
          params::load<DriftFilterParams>(YAML::Load("{gate_probability: 1.5}"), "drift_estimator");
        } catch (const params::ParamError& e) {
          EXPECT_STREQ(e.what(), "drift_estimator: parameter 'gate_probability' = 1.5 violates rule: in (0, 1)");
          throw;
        }
      },
      params::ParamError);
  EXPECT_THROW(params::load<DriftFilterParams>(YAML::Load("{q_dist: [1, 1, 1]}"), "drift_estimator"),
               params::ParamError);
}

}  // namespace
}  // namespace swarmsight::estimation
