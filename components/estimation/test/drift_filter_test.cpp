#include "swarmsight/estimation/drift_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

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
DriftFilter three_moved_drones(const DriftFilterParams& params = default_params()) {
  DriftFilter f(params);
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
    ASSERT_EQ(sut.update(m).outcome, UpdateOutcome::kOk) << k;
  }
  const Eigen::MatrixXd P = sut.covariance();
  EXPECT_EQ(max_abs_diff(P, P.transpose()), 0.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff());
  EXPECT_GE(P.diagonal().minCoeff(), 0.0);
}

// A VIO reset (docs/reliability.md): the drone's block is re-initialised in
// place, its correlations cut, everything else bit-identical.
TEST(DriftFilter, ResetDroneReinitialisesOnlyThatDrone) {
  // The per-sample distance rule (smoothing 0, step 0), so the step after the
  // reset counts exactly |Δp| = 1 m: a distance estimate left from before the
  // reset would count the 50 m jump instead.
  DriftFilterParams raw = default_params();
  raw.distance_smoothing_s = 0.0;
  raw.distance_step = 0.0;
  DriftFilter sut = three_moved_drones(raw);
  ASSERT_EQ(sut.update(measurement(0, 1, sut)).outcome, UpdateOutcome::kOk);
  ASSERT_EQ(sut.update(measurement(1, 2, sut)).outcome, UpdateOutcome::kOk);
  const Eigen::MatrixXd P = sut.covariance();
  const Eigen::VectorXd x = sut.state();
  ASSERT_GT(sut.cross_covariance(0, 1)->norm(), 1e-6);

  ASSERT_TRUE(sut.reset_drone(1, Eigen::Vector3d(1, 2, 3), 4.0, 2.0, Eigen::Vector3d(50, 0, 0)));

  EXPECT_EQ(*sut.drift(1), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(*sut.drift_covariance(1), 4.0 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(sut.cross_covariance(0, 1)->norm(), 0.0);
  EXPECT_EQ(sut.cross_covariance(1, 2)->norm(), 0.0);
  EXPECT_EQ(sut.cross_covariance(2, 1)->norm(), 0.0);
  const Eigen::MatrixXd P2 = sut.covariance();
  for (Eigen::Index r = 0; r < 9; ++r)
    for (Eigen::Index c = 0; c < 9; ++c)
      if (r / 3 != 1 && c / 3 != 1) EXPECT_EQ(P2(r, c), P(r, c)) << r << "," << c;
  EXPECT_EQ(sut.state().head<3>(), x.head<3>());
  EXPECT_EQ(sut.state().tail<3>(), x.tail<3>());
  // Propagation restarts at the given odometry: 1 m later adds q_distance·1 m.
  EXPECT_EQ(sut.last_odometry(1)->p_WB_vio, Eigen::Vector3d(50, 0, 0));
  ASSERT_EQ(sut.propagate(1, 3.0, Eigen::Vector3d(51, 0, 0)), PropagateOutcome::kOk);
  EXPECT_NEAR((*sut.drift_covariance(1))(0, 0), 4.0 + 0.004 + 1e-5, 1e-12);
}

TEST(DriftFilter, ResetDroneRefusesUnknownDroneAndBadNumbers) {
  DriftFilter sut = three_moved_drones();
  const Eigen::MatrixXd P = sut.covariance();
  EXPECT_FALSE(sut.reset_drone(7, Eigen::Vector3d::Zero(), 1.0, 0.0, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(sut.reset_drone(0, Eigen::Vector3d(NAN, 0, 0), 1.0, 0.0, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(sut.reset_drone(0, Eigen::Vector3d::Zero(), -1.0, 0.0, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(sut.reset_drone(0, Eigen::Vector3d::Zero(), INFINITY, 0.0, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(sut.reset_drone(0, Eigen::Vector3d::Zero(), 1.0, NAN, Eigen::Vector3d::Zero()));
  EXPECT_EQ(sut.covariance(), P);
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

// A detection's covariance must be one a sensor can report: a peer's
// 5e-324 m² (the smallest double) would collapse the filter's uncertainty
// along that axis, and a 1e300 m² axis rotated into the world frame leaves
// the other axes' variances below its rounding error. Each is PSD, so the
// PSD check alone let them through (docs/security.md).
TEST(DriftFilter, RefusesAMeasurementVarianceNoSensorReports) {
  DriftFilter sut = three_moved_drones();
  for (double v : {5e-324, 1e-300, 1e-12, 1e300, 1e9}) {
    RelativeMeasurement m = measurement(0, 1, sut);
    m.N_O = Eigen::Vector3d(v, 0.01, 0.01).asDiagonal();
    EXPECT_EQ(sut.update(m).outcome, UpdateOutcome::kInvalid) << v;
  }
  EXPECT_EQ(sut.counters().updates_invalid, 5u);
  // Plausible ones still apply: millimetre to tens of metres.
  for (double v : {1e-6, 1e-4, 0.09, 100.0}) {
    RelativeMeasurement ok = measurement(0, 1, sut);
    ok.N_O = v * Eigen::Matrix3d::Identity();
    EXPECT_EQ(sut.update(ok).outcome, UpdateOutcome::kOk) << v;
  }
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
  DriftFilterParams p;
  p.vio_position_noise = {0.0, 0.0, 0.0};  // else the VIO pose noise alone makes S > 0
  p.vio_attitude_noise = 0.0;
  DriftFilter sut(p);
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

TEST(DriftFilter, PropagationWithRawSamplesAddsDistanceAndTimeVariance) {
  // distance_smoothing_s = 0 and distance_step = 0: the per-sample |Δp| rule
  // of issue 3 (what the shared replay oracle implements).
  DriftFilterParams p;
  p.q_distance = {0.004, 0.003, 0.001};
  p.q_time = {1e-3, 2e-3, 3e-3};
  p.distance_smoothing_s = 0.0;
  p.distance_step = 0.0;
  DriftFilter sut(p);
  sut.add_drone(5, 0.0);
  sut.propagate(5, 10.0, Eigen::Vector3d(0, 0, 0));

  EXPECT_EQ(sut.propagate(5, 12.0, Eigen::Vector3d(3, 4, 0)), PropagateOutcome::kOk);

  // |Δp| = 5 m, Δt = 2 s.
  const Eigen::Matrix3d expected = Eigen::Vector3d(0.004 * 5 + 1e-3 * 2, 0.003 * 5 + 2e-3 * 2,
                                                   0.001 * 5 + 3e-3 * 2).asDiagonal();
  EXPECT_LT(max_abs_diff(*sut.drift_covariance(5), expected), 1e-15);
}

// ---- travelled distance: robust to VIO rate and per-sample noise ----------

// A 100 m flight at 1 m/s, 1 m up: 30 m along +x, a left quarter circle of
// radius 3 m, along +y, a right quarter circle, then +x to 100 m in total.
// The tests hover 2 s at the start (the filter's warm-up of 3τ = 0.9 s after
// the first odometry counts no distance) and then fly it in 100 s.
Eigen::Vector3d flight_path(double s) {
  const double r = 3.0, arc = 0.5 * M_PI * r, leg = 30.0;
  if (s <= leg) return {s, 0.0, 1.0};
  s -= leg;
  if (s <= arc) return {leg + r * std::sin(s / r), r - r * std::cos(s / r), 1.0};
  s -= arc;
  const Eigen::Vector3d c1(leg + r, r, 1.0);  // end of the first turn
  if (s <= leg) return c1 + Eigen::Vector3d(0.0, s, 0.0);
  s -= leg;
  const Eigen::Vector3d c2 = c1 + Eigen::Vector3d(0.0, leg, 0.0);
  if (s <= arc) return c2 + Eigen::Vector3d(r - r * std::cos(s / r), r * std::sin(s / r), 0.0);
  s -= arc;
  return c2 + Eigen::Vector3d(r + s, r, 0.0);
}

// Params with q_time = 0 and q_distance = 1 m²/m on x, so P_xx is the
// distance counted [m].
DriftFilterParams distance_params() {
  DriftFilterParams p;
  p.q_distance = {1.0, 1.0, 1.0};
  p.q_time = {0.0, 0.0, 0.0};
  return p;
}

// Flies `path(v t)` for `duration` s, sampled at `rate_hz` with white noise
// `sigma` [m] per axis per sample (seeded); returns the distance counted [m].
template <class Path>
double counted_distance(const DriftFilterParams& p, Path path, double duration, double rate_hz, double sigma,
                        std::uint32_t seed) {
  DriftFilter sut(p);
  sut.add_drone(0, 0.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, sigma > 0.0 ? sigma : 1.0);
  const int samples = static_cast<int>(std::lround(duration * rate_hz));
  for (int k = 0; k <= samples; ++k) {
    const double t = k / rate_hz;
    Eigen::Vector3d p_vio = path(t);
    if (sigma > 0.0) p_vio += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    sut.propagate(0, t, p_vio);
  }
  return (*sut.drift_covariance(0))(0, 0) / p.q_distance[0];
}

TEST(DriftFilter, DistanceOverHundredMetresDoesNotDependOnVioRate) {
  const auto path = [](double t) { return flight_path(std::max(0.0, t - 2.0)); };
  const double d50 = counted_distance(distance_params(), path, 102.0, 50.0, 0.0, 1);
  const double d200 = counted_distance(distance_params(), path, 102.0, 200.0, 0.0, 1);
  RecordProperty("distance_50Hz_m", std::to_string(d50));
  RecordProperty("distance_200Hz_m", std::to_string(d200));
  EXPECT_NEAR(d50 / d200, 1.0, 0.05) << d50 << " m at 50 Hz, " << d200 << " m at 200 Hz";
  // And it is the distance flown (lag of the low-pass + the open chord at the
  // end + the corners cut: < 1 m).
  EXPECT_NEAR(d50, 100.0, 1.0);
  EXPECT_NEAR(d200, 100.0, 1.0);
}

TEST(DriftFilter, DistanceOverHundredMetresDoesNotDependOnVioSampleNoise) {
  const auto path = [](double t) { return flight_path(std::max(0.0, t - 2.0)); };
  for (double rate : {50.0, 200.0}) {
    const double clean = counted_distance(distance_params(), path, 102.0, rate, 0.0, 1);
    const double noisy = counted_distance(distance_params(), path, 102.0, rate, 0.2, 2024);
    RecordProperty("distance_sigma0.2_" + std::to_string(static_cast<int>(rate)) + "Hz_m", std::to_string(noisy));
    EXPECT_NEAR(noisy / clean, 1.0, 0.05) << rate << " Hz: " << noisy << " m with 0.2 m noise, " << clean
                                          << " m without";
  }
}

TEST(DriftFilter, RawSampleRuleCountsVioNoiseAsDistance) {
  // The rule this replaced (τ = 0, step 0): Σ|Δp| over raw samples. At 200 Hz
  // with 2 cm noise, 100 m count as ~900 m (issue 14); the default does not.
  DriftFilterParams raw = distance_params();
  raw.distance_smoothing_s = 0.0;
  raw.distance_step = 0.0;
  const auto path = [](double t) { return flight_path(std::max(0.0, t - 2.0)); };
  const double old_rule = counted_distance(raw, path, 102.0, 200.0, 0.02, 7);
  const double new_rule = counted_distance(distance_params(), path, 102.0, 200.0, 0.02, 7);
  RecordProperty("old_rule_200Hz_sigma0.02_m", std::to_string(old_rule));
  RecordProperty("new_rule_200Hz_sigma0.02_m", std::to_string(new_rule));
  EXPECT_GT(old_rule, 800.0);
  EXPECT_NEAR(new_rule, 100.0, 1.0);
}

TEST(DriftFilter, HoverWithNoisyVioCountsNoDistance) {
  const auto hover = [](double) { return Eigen::Vector3d(3.0, -2.0, 1.0); };
  for (double rate : {50.0, 200.0})
    for (double sigma : {0.02, 0.2})
      for (std::uint32_t seed : {11u, 12u, 13u})
        EXPECT_EQ(counted_distance(distance_params(), hover, 100.0, rate, sigma, seed), 0.0)
            << rate << " Hz, sigma " << sigma << " m, seed " << seed;
  // q_time still grows the variance at hover.
  DriftFilterParams p;
  DriftFilter sut(p);
  sut.add_drone(0, 0.0);
  sut.propagate(0, 0.0, hover(0.0));
  sut.propagate(0, 10.0, hover(10.0) + Eigen::Vector3d(0.01, 0.0, 0.0));
  EXPECT_NEAR((*sut.drift_covariance(0))(0, 0), p.q_time[0] * 10.0, 1e-15);
}

TEST(DriftFilter, SlowCreepAtHoverIsCountedOnceItLeavesTheStep) {
  // 2 cm/s for 100 s with 2 cm noise: 2 m travelled, counted in 0.3 m chords.
  const auto creep = [](double t) { return Eigen::Vector3d(0.02 * t, 0.0, 1.0); };
  const double d = counted_distance(distance_params(), creep, 100.0, 200.0, 0.02, 3);
  RecordProperty("creep_m", std::to_string(d));
  EXPECT_GE(d, 1.4);
  EXPECT_LE(d, 2.1);
}

TEST(DriftFilter, CountsChordOnlyWhenItReachesTheStep) {
  DriftFilterParams p = distance_params();
  p.distance_smoothing_s = 0.0;  // raw positions, chords of 0.5 m
  p.distance_step = 0.5;  // (not the default 0.3 m, to test the rule itself)
  DriftFilter sut(p);
  sut.add_drone(0, 0.0);
  sut.propagate(0, 0.0, Eigen::Vector3d::Zero());
  sut.propagate(0, 1.0, Eigen::Vector3d(0.3, 0.0, 0.0));
  EXPECT_EQ((*sut.drift_covariance(0))(0, 0), 0.0);  // 0.3 m from the anchor
  sut.propagate(0, 2.0, Eigen::Vector3d(0.0, 0.0, 0.0));
  EXPECT_EQ((*sut.drift_covariance(0))(0, 0), 0.0);  // back: a round trip inside the step is no travel
  sut.propagate(0, 3.0, Eigen::Vector3d(0.0, 0.6, 0.0));
  EXPECT_NEAR((*sut.drift_covariance(0))(0, 0), 0.6, 1e-15);
  EXPECT_EQ(sut.last_odometry(0)->p_anchor, Eigen::Vector3d(0.0, 0.6, 0.0));
}

TEST(DriftFilter, SmoothedPositionOfStraightFlightDoesNotDependOnRate) {
  // The low-pass is discretised exactly for a position linear between
  // samples: 50 Hz, 200 Hz and irregular samples end at the same s.
  const auto line = [](double t) { return Eigen::Vector3d(1.5 * t, -0.5 * t, 1.0 + 0.1 * t); };
  std::vector<Eigen::Vector3d> ends;
  for (const std::vector<double>& dts : {std::vector<double>{0.02}, std::vector<double>{0.005},
                                         std::vector<double>{0.003, 0.05, 0.011, 0.2}}) {
    DriftFilter sut(DriftFilterParams{});
    sut.add_drone(0, 0.0);
    double t = 0.0;
    sut.propagate(0, t, line(t));
    for (std::size_t k = 0; t < 10.0; ++k) {
      t = std::min(10.0, t + dts[k % dts.size()]);
      sut.propagate(0, t, line(t));
    }
    ends.push_back(sut.last_odometry(0)->p_smoothed);
  }
  // At 10 s the low-pass lags the position by v τ (1 − e^{−t/τ}) ≈ v τ.
  const Eigen::Vector3d lag = line(10.0) - ends[0];
  EXPECT_NEAR(lag.norm(), Eigen::Vector3d(1.5, -0.5, 0.1).norm() * 0.3, 1e-6);
  EXPECT_LT((ends[1] - ends[0]).norm(), 1e-9);
  EXPECT_LT((ends[2] - ends[0]).norm(), 1e-9);
}

// ---- VIO pose noise in the innovation covariance --------------------------

TEST(DriftFilter, InnovationCovarianceIncludesVioPositionAndAttitudeNoise) {
  DriftFilterParams p;
  p.vio_position_noise = {0.02, 0.03, 0.04};
  p.vio_attitude_noise = 0.01;
  DriftFilter sut(p);
  sut.add_drone(0, 0.0);  // P = 0: S is the measurement noise alone
  sut.add_drone(1, 0.0);
  RelativeMeasurement m = measurement(0, 1, sut);
  m.q_WO_vio = yaw_quaternion(0.5 * M_PI);
  m.p_OT_O = Eigen::Vector3d(2.0, 0.0, 0.0);  // z̃ = R z_B = (0, 2, 0)
  m.N_O = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();

  const auto inn = sut.innovation(m);

  ASSERT_TRUE(inn.has_value());
  // R N_B Rᵀ (yaw 90°: x ↔ y) + 2 σ_p² + σ_θ² (|z̃|² I − z̃ z̃ᵀ) = + 1e-4·diag(4, 0, 4).
  const Eigen::Matrix3d expected =
      Eigen::Vector3d(0.02 + 2 * 0.0004 + 4e-4, 0.01 + 2 * 0.0009, 0.03 + 2 * 0.0016 + 4e-4).asDiagonal();
  EXPECT_LT(max_abs_diff(inn->S, expected), 1e-15) << inn->S;
}

TEST(DriftFilter, VioPositionNoiseWidensTheGate) {
  // A 0.6 m residual on x: with N = 0.01 m² alone it is 6σ (gated); with
  // 0.2 m VIO noise on both drones S_xx = 0.09 m², i.e. 2σ (applied).
  for (double sigma_p : {0.0, 0.2}) {
    DriftFilterParams p;
    p.vio_position_noise = {sigma_p, sigma_p, sigma_p};
    p.vio_attitude_noise = 0.0;
    DriftFilter sut(p);
    sut.add_drone(0, 0.0);
    sut.add_drone(1, 0.0);
    RelativeMeasurement m = measurement(0, 1, sut);
    m.p_OT_O += Eigen::Vector3d(0.6, 0.0, 0.0);
    const UpdateResult res = sut.update(m);
    EXPECT_EQ(res.outcome, sigma_p > 0.0 ? UpdateOutcome::kOk : UpdateOutcome::kGated) << sigma_p;
    EXPECT_NEAR(res.mahalanobis_sq, sigma_p > 0.0 ? 4.0 : 36.0, 1e-9);
  }
}

TEST(DriftFilter, InnovationIsConsistentWhenVioPosesAreNoisy) {
  // Monte Carlo (seeded): true relative position seen with detector noise N
  // from VIO poses carrying white position noise σ_p and attitude noise σ_θ.
  // With the VIO terms in S the mean normalised innovation squared is 3
  // (χ²(3)); without them it is far above.
  const double sigma_p = 0.1, sigma_th = 0.03, sigma_d = 0.05;
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noise = [&](double s) { return Eigen::Vector3d(s * gauss(rng), s * gauss(rng), s * gauss(rng)); };
  double nis_with = 0.0, nis_without = 0.0;
  const int trials = 4000;
  for (int k = 0; k < trials; ++k) {
    DriftFilterParams with;
    with.vio_position_noise = {sigma_p, sigma_p, sigma_p};
    with.vio_attitude_noise = sigma_th;
    DriftFilterParams without = with;
    without.vio_position_noise = {0.0, 0.0, 0.0};
    without.vio_attitude_noise = 0.0;
    const Eigen::Vector3d p_i(0.0, 0.0, 1.0), p_j(2.0, 1.5, 1.2);
    const double yaw = 0.4;
    const Eigen::Vector3d th = noise(sigma_th);
    RelativeMeasurement m;
    m.observer = 0;
    m.target = 1;
    m.p_WO_vio = p_i + noise(sigma_p);
    m.p_WT_vio = p_j + noise(sigma_p);
    // The detector measures in the TRUE body frame; the filter rotates with the noisy VIO attitude.
    const Eigen::Quaterniond q_true = yaw_quaternion(yaw);
    m.q_WO_vio = q_true * Eigen::Quaterniond(Eigen::AngleAxisd(th.norm(), th.normalized()));
    m.p_OT_O = q_true.conjugate() * (p_j - p_i) + noise(sigma_d);
    m.N_O = sigma_d * sigma_d * Eigen::Matrix3d::Identity();
    for (auto* pr : {&with, &without}) {
      DriftFilter f(*pr);
      f.add_drone(0, 0.0);
      f.add_drone(1, 0.0);
      const auto inn = f.innovation(m);
      ASSERT_TRUE(inn.has_value());
      (pr == &with ? nis_with : nis_without) += inn->r.dot(inn->S.ldlt().solve(inn->r)) / trials;
    }
  }
  RecordProperty("nis_with", std::to_string(nis_with));
  RecordProperty("nis_without", std::to_string(nis_without));
  EXPECT_NEAR(nis_with, 3.0, 0.25);
  EXPECT_GT(nis_without, 6.0);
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
  EXPECT_EQ(sut.propagate(1, 1e308, Eigen::Vector3d(-1e300, -1e300, -1e300)), PropagateOutcome::kOk);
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

  ASSERT_EQ(sut.update(m).outcome, UpdateOutcome::kOk);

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
    EXPECT_EQ(f->propagate(1, t_next, Eigen::Vector3d(3, 3, 3)), PropagateOutcome::kOk);
    EXPECT_EQ(f->update(m).outcome, UpdateOutcome::kOk);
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
  const common::Status st = sut.import_snapshot(s);
  EXPECT_STREQ(st.reason(), "invalid_snapshot");
  EXPECT_EQ(st.detail(), "filter snapshot refused: covariance_upper has 20 numbers, expected 3n(3n+1)/2 = 21");
}

TEST_F(DriftFilterSnapshotImport, RefusesNaNDrift) {
  DriftFilterSnapshot s = good;
  s.drift[4] = std::nan("");
  EXPECT_EQ(sut.import_snapshot(s).detail(), "filter snapshot refused: drift[4] is not finite");
}

TEST_F(DriftFilterSnapshotImport, RefusesDuplicateDroneId) {
  DriftFilterSnapshot s = good;
  s.drone_ids[1] = 1;
  EXPECT_EQ(sut.import_snapshot(s).detail(), "filter snapshot refused: drone id 1 appears twice");
}

TEST_F(DriftFilterSnapshotImport, RefusesNegativeVariance) {
  DriftFilterSnapshot s = good;
  s.covariance_upper[0] = -0.1;
  EXPECT_EQ(sut.import_snapshot(s).detail(), "filter snapshot refused: covariance diagonal 0 is negative");
}

TEST_F(DriftFilterSnapshotImport, RefusesCovarianceThatIsNotPsd) {
  DriftFilterSnapshot s = good;
  s.covariance_upper[1] = 0.9;  // P(0,1) > sqrt(0.5 * 0.5)
  const common::Status st = sut.import_snapshot(s);
  EXPECT_NE(st.detail().find("not positive semi-definite"), std::string::npos) << st.message();
}

TEST_F(DriftFilterSnapshotImport, RefusesWrongLastOdometryCount) {
  DriftFilterSnapshot s = good;
  s.last_odometry.pop_back();
  EXPECT_EQ(sut.import_snapshot(s).detail(), "filter snapshot refused: last_odometry has 1 entries, expected 2");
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
