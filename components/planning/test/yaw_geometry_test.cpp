#include "swarmsight/planning/yaw_geometry.hpp"

#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/chi2.hpp"

namespace swarmsight::planning {
namespace {

const double kS = chi2_quantile(0.95, 2);  // 5.991
const double kFov = 80.0 * kPi / 180.0;
double deg(double d) { return d * kPi / 180.0; }

Eigen::Matrix2d rotated_cov(double s1, double s2, double alpha) {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(alpha).toRotationMatrix();
  return R * Eigen::Vector2d(s1 * s1, s2 * s2).asDiagonal() * R.transpose();
}

// min over t of the ellipse's quadratic form along the line p_O + t·u(θ):
// exactly 1 iff the line is tangent to {q <= 1}; also returns the minimiser.
double line_min_quad(const Eigen::Vector2d& p_O, double theta, const Eigen::Vector2d& p_T,
                     const Eigen::Matrix2d& C, double* t_star = nullptr) {
  const Eigen::Matrix2d Q = (kS * C).inverse();
  const Eigen::Vector2d e = p_O - p_T;
  const Eigen::Vector2d u(std::cos(theta), std::sin(theta));
  const double uqu = u.dot(Q * u), uqe = u.dot(Q * e);
  if (t_star) *t_star = -uqe / uqu;
  return e.dot(Q * e) - uqe * uqe / uqu;
}

// Largest |bearing − yaw| over the ellipse boundary (dense sampling).
double max_offset_from(double yaw, const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                       const Eigen::Matrix2d& C) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(C);
  const Eigen::Matrix2d L =
      es.eigenvectors() * (kS * es.eigenvalues().cwiseMax(0.0)).cwiseSqrt().asDiagonal();
  double worst = 0.0;
  for (int k = 0; k < 3600; ++k) {
    const double phi = 2.0 * kPi * k / 3600.0;
    const Eigen::Vector2d x = p_T + L * Eigen::Vector2d(std::cos(phi), std::sin(phi)) - p_O;
    worst = std::max(worst, std::abs(angle_diff(std::atan2(x.y(), x.x()), yaw)));
  }
  return worst;
}

TEST(EllipseBearings, CircleSubtendsTheArcsineOfRadiusOverDistance) {
  const double sigma = 0.3, D = 2.5;
  const auto sut = ellipse_bearings({0, 0}, {0, D}, sigma * sigma * Eigen::Matrix2d::Identity(), kS);
  const double half = std::asin(std::sqrt(kS) * sigma / D);
  EXPECT_NEAR(sut.centre, kPi / 2, 1e-12);
  EXPECT_NEAR(sut.lo, kPi / 2 - half, 1e-9);
  EXPECT_NEAR(sut.hi, kPi / 2 + half, 1e-9);
  EXPECT_FALSE(sut.observer_inside);
}

TEST(EllipseBearings, BothBoundingRaysAreTangentToARotatedEllipse) {
  const Eigen::Vector2d p_O(0.3, -0.2), p_T(2.0, 1.1);
  const Eigen::Matrix2d C = rotated_cov(0.35, 0.08, deg(60));
  const auto sut = ellipse_bearings(p_O, p_T, C, kS);
  double t_lo = 0, t_hi = 0;
  EXPECT_NEAR(line_min_quad(p_O, sut.lo, p_T, C, &t_lo), 1.0, 1e-9);
  EXPECT_NEAR(line_min_quad(p_O, sut.hi, p_T, C, &t_hi), 1.0, 1e-9);
  EXPECT_GT(t_lo, 0.0);  // the tangent point is in front, not behind
  EXPECT_GT(t_hi, 0.0);
  EXPECT_LT(sut.lo, sut.centre);
  EXPECT_GT(sut.hi, sut.centre);
}

TEST(EllipseBearings, WideArcNearAnElongatedEllipseStaysTangent) {
  // Observer just beside the middle of a long thin ellipse: > 90° either side
  // of the centre bearing is possible, the tangent points are far to the sides.
  const Eigen::Vector2d p_O(0, 0), p_T(0.0, 0.5);
  const Eigen::Matrix2d C = rotated_cov(0.8, 0.05, 0.0);
  const auto sut = ellipse_bearings(p_O, p_T, C, kS);
  ASSERT_FALSE(sut.observer_inside);
  EXPECT_GT(sut.hi - sut.lo, deg(120));
  EXPECT_NEAR(line_min_quad(p_O, sut.lo, p_T, C), 1.0, 1e-9);
  EXPECT_NEAR(line_min_quad(p_O, sut.hi, p_T, C), 1.0, 1e-9);
}

TEST(EllipseBearings, ZeroCovarianceIsTheBearingToThePoint) {
  const auto sut = ellipse_bearings({1, 1}, {0, 2}, Eigen::Matrix2d::Zero(), kS);
  EXPECT_NEAR(sut.centre, deg(135), 1e-12);
  EXPECT_EQ(sut.lo, sut.centre);
  EXPECT_EQ(sut.hi, sut.centre);
  EXPECT_FALSE(sut.observer_inside);
}

TEST(EllipseBearings, SegmentCovarianceIsBoundedByItsEnds) {
  // Rank-1: all the uncertainty along y; the ends are at p_T ± sqrt(s)·0.4·ŷ.
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  C(1, 1) = 0.16;
  const auto sut = ellipse_bearings({0, 0}, {2, 0}, C, kS);
  const double half = std::atan(std::sqrt(kS) * 0.4 / 2.0);
  EXPECT_NEAR(sut.lo, -half, 1e-9);
  EXPECT_NEAR(sut.hi, half, 1e-9);
}

TEST(EllipseBearings, ObserverInsideTheEllipseSeesItAllAround) {
  const auto sut = ellipse_bearings({0, 0}, {0.5, 0}, 0.25 * Eigen::Matrix2d::Identity(), kS);
  EXPECT_TRUE(sut.observer_inside);
  EXPECT_NEAR(sut.hi - sut.lo, 2 * kPi, 1e-12);
}

TEST(SolveYaw, LeadingLeftEdgeEndsTangentToTheFarSide) {
  // Target at 90° to the left, FoV ±40° around heading 0: turn left (ccw)
  // until the left edge ψ + fov/2 touches the far (left) side of the ellipse.
  const Eigen::Vector2d p_O(0, 0), p_T(0, 2.5);
  const Eigen::Matrix2d C = rotated_cov(0.3, 0.15, deg(20));
  const auto sut = solve_yaw(p_O, 0.0, p_T, C, kS, kFov);
  EXPECT_GT(sut.delta, 0.0);
  EXPECT_FALSE(sut.partial);
  double t = 0;
  EXPECT_NEAR(line_min_quad(p_O, sut.desired_yaw + kFov / 2, p_T, C, &t), 1.0, 1e-9);
  EXPECT_GT(t, 0.0);
  EXPECT_NEAR(max_offset_from(sut.desired_yaw, p_O, p_T, C), kFov / 2, 1e-5);
}

TEST(SolveYaw, TurningRightTheRightEdgeEndsTangentAsInThePaperFigure) {
  const Eigen::Vector2d p_O(0, 0), p_T(1.0, -2.0);
  const Eigen::Matrix2d C = rotated_cov(0.4, 0.1, deg(-30));
  const auto sut = solve_yaw(p_O, 0.0, p_T, C, kS, kFov);
  EXPECT_LT(sut.delta, 0.0);
  double t = 0;
  EXPECT_NEAR(line_min_quad(p_O, sut.desired_yaw - kFov / 2, p_T, C, &t), 1.0, 1e-9);
  EXPECT_GT(t, 0.0);
  EXPECT_NEAR(sut.bearings.lo, sut.desired_yaw - kFov / 2, 1e-12);
}

TEST(SolveYaw, DoesNotTurnWhenTheEllipseIsAlreadyInView) {
  const auto sut = solve_yaw({0, 0}, deg(5), {2.5, 0.3}, rotated_cov(0.2, 0.1, 0.3), kS, kFov);
  EXPECT_EQ(sut.delta, 0.0);
  EXPECT_NEAR(sut.desired_yaw, deg(5), 1e-15);
  EXPECT_FALSE(sut.partial);
}

// Bearing interval [centre + lo, centre + hi] by dense sampling of the
// boundary: an independent check of the closed-form tangents.
std::pair<double, double> sampled_interval(const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                                           const Eigen::Matrix2d& C, double centre) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(C);
  const Eigen::Matrix2d L =
      es.eigenvectors() * (kS * es.eigenvalues().cwiseMax(0.0)).cwiseSqrt().asDiagonal();
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k < 36000; ++k) {
    const double phi = 2.0 * kPi * k / 36000.0;
    const Eigen::Vector2d x = p_T + L * Eigen::Vector2d(std::cos(phi), std::sin(phi)) - p_O;
    const double r = angle_diff(std::atan2(x.y(), x.x()), centre);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return {lo, hi};
}

TEST(SolveYaw, TurnIsTheLeastRotationThatFitsTheWholeEllipse) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 100 && checked < 40; ++trial) {
    const Eigen::Vector2d p_O(U(rng), U(rng));
    const double bearing = kPi * U(rng), dist = 2.0 + U(rng);
    const Eigen::Vector2d p_T = p_O + dist * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const Eigen::Matrix2d C = rotated_cov(0.05 + 0.15 * (1 + U(rng)), 0.02 + 0.05 * (1 + U(rng)),
                                          kPi * U(rng));
    const double yaw = kPi * U(rng);
    const auto sut = solve_yaw(p_O, yaw, p_T, C, kS, kFov);
    if (sut.partial) continue;
    ++checked;
    const double c = sut.bearings.centre;
    const auto [lo, hi] = sampled_interval(p_O, p_T, C, c);
    const auto fits = [&, lo = lo, hi = hi](double psi, double tol) {
      const double off = angle_diff(c + lo, psi);
      return off >= -kFov / 2 - tol && off + (hi - lo) <= kFov / 2 + tol;
    };
    // The whole ellipse is in view ...
    EXPECT_TRUE(fits(sut.desired_yaw, 1e-6)) << trial;
    // ... and no smaller rotation achieves it (brute force over 0.01° steps).
    double best = 10.0;
    for (int k = 0; k <= 18000 && best > 9.0; ++k)
      for (const double sign : {1.0, -1.0})
        if (best > 9.0 && fits(yaw + sign * deg(0.01) * k, 0.0)) best = deg(0.01) * k;
    EXPECT_LE(std::abs(sut.delta), best + 1e-6) << trial;
    EXPECT_GE(std::abs(sut.delta), best - deg(0.011)) << trial;
  }
  EXPECT_EQ(checked, 40);
}

TEST(SolveYaw, WrapsAroundPiTurningCounterClockwiseFrom170To190) {
  // Heading 170°, point target at -170° (= 190°), a 10° FoV: the least turn is
  // +15° through ±180°, not -335°.
  const auto sut = solve_yaw({0, 0}, deg(170), {std::cos(deg(-170)), std::sin(deg(-170))},
                             Eigen::Matrix2d::Zero(), kS, deg(10));
  EXPECT_NEAR(sut.delta, deg(15), 1e-12);
  EXPECT_NEAR(sut.desired_yaw, deg(-175), 1e-12);
}

TEST(SolveYaw, WrapsAroundPiTurningClockwiseFromMinus170To170) {
  const auto sut = solve_yaw({0, 0}, deg(-170), {std::cos(deg(170)), std::sin(deg(170))},
                             Eigen::Matrix2d::Zero(), kS, deg(10));
  EXPECT_NEAR(sut.delta, deg(-15), 1e-12);
  EXPECT_NEAR(sut.desired_yaw, deg(175), 1e-12);
}

TEST(SolveYaw, WithinFovAcrossPiNeedsNoTurn) {
  // Heading 170°, FoV ±40°: the point at -170° is 20° inside the left edge.
  const auto sut = solve_yaw({0, 0}, deg(170), {std::cos(deg(-170)), std::sin(deg(-170))},
                             Eigen::Matrix2d::Zero(), kS, kFov);
  EXPECT_EQ(sut.delta, 0.0);
}

TEST(SolveYaw, ZeroCovariancePutsTheLeadingEdgeOnThePoint) {
  const auto sut = solve_yaw({0, 0}, 0.0, {0, 2}, Eigen::Matrix2d::Zero(), kS, kFov);
  EXPECT_NEAR(sut.desired_yaw, deg(90) - kFov / 2, 1e-12);
  EXPECT_FALSE(sut.partial);
}

TEST(SolveYaw, EllipseWiderThanTheFovIsCentredAndPartial) {
  const Eigen::Vector2d p_O(0, 0), p_T(0, 1.5);
  const Eigen::Matrix2d C = rotated_cov(0.8, 0.1, 0.0);  // long across the line of sight
  const auto sut = solve_yaw(p_O, 0.0, p_T, C, kS, kFov);
  EXPECT_TRUE(sut.partial);
  EXPECT_GT(sut.bearings.hi - sut.bearings.lo, kFov);
  EXPECT_NEAR(sut.desired_yaw, 0.5 * (sut.bearings.lo + sut.bearings.hi), 1e-12);
}

TEST(SolveYaw, ObserverInsideTheEllipseAimsAtTheMeanAndIsPartial) {
  const auto sut = solve_yaw({0, 0}, 0.0, {-0.5, 0.1}, 0.5 * Eigen::Matrix2d::Identity(), kS, kFov);
  EXPECT_TRUE(sut.partial);
  EXPECT_TRUE(sut.bearings.observer_inside);
  EXPECT_NEAR(sut.desired_yaw, std::atan2(0.1, -0.5), 1e-12);
}

TEST(SolveYaw, ObserverOnTheTargetEstimateKeepsItsHeading) {
  const auto sut = solve_yaw({1, 1}, 0.7, {1, 1}, 0.1 * Eigen::Matrix2d::Identity(), kS, kFov);
  EXPECT_TRUE(sut.partial);
  EXPECT_EQ(sut.delta, 0.0);
}

TEST(SolveYaw, TargetEstimateItselfIsAlwaysInView) {
  // The estimated position is the ellipse centre: inside the FoV whenever the
  // ellipse fits, including when it is tiny.
  const Eigen::Vector2d p_O(0, 0), p_T(-2.0, -1.0);
  const auto sut = solve_yaw(p_O, 0.0, p_T, 1e-6 * Eigen::Matrix2d::Identity(), kS, kFov);
  EXPECT_LE(std::abs(angle_diff(std::atan2(-1.0, -2.0), sut.desired_yaw)), kFov / 2 + 1e-12);
}

TEST(EllipsePolygon, PointsLieOnTheScaledEllipse) {
  const Eigen::Matrix2d C = rotated_cov(0.3, 0.1, 0.4);
  const Eigen::Vector2d p_T(1.0, -2.0);
  const auto sut = ellipse_polygon(p_T, C, kS, 36);
  ASSERT_EQ(sut.size(), 36u);
  const Eigen::Matrix2d Q = (kS * C).inverse();
  for (const auto& x : sut) EXPECT_NEAR((x - p_T).dot(Q * (x - p_T)), 1.0, 1e-9);
}

}  // namespace
}  // namespace swarmsight::planning
