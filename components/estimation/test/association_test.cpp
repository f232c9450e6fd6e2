#include "swarmsight/estimation/association.hpp"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace swarmsight::estimation {
namespace {

// Brute force over all injective row→column maps (small sizes only).
double best_cost_brute_force(const Eigen::MatrixXd& c) {
  std::vector<int> cols(static_cast<std::size_t>(c.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0.0;
    for (Eigen::Index r = 0; r < c.rows(); ++r) s += c(r, cols[static_cast<std::size_t>(r)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(SolveAssignment, FindsOptimumOnRandomMatrices) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 5;
    const int cols = rows + trial % 3;
    Eigen::MatrixXd c(rows, cols);
    for (int k = 0; k < rows * cols; ++k) c(k / cols, k % cols) = u(rng);

    const std::vector<int> sut = solve_assignment(c);

    double s = 0.0;
    std::vector<int> used;
    for (int r = 0; r < rows; ++r) {
      ASSERT_GE(sut[static_cast<std::size_t>(r)], 0);
      used.push_back(sut[static_cast<std::size_t>(r)]);
      s += c(r, sut[static_cast<std::size_t>(r)]);
    }
    std::sort(used.begin(), used.end());
    EXPECT_TRUE(std::adjacent_find(used.begin(), used.end()) == used.end()) << "not one-to-one";
    EXPECT_NEAR(s, best_cost_brute_force(c), 1e-9) << "trial " << trial;
  }
}

TEST(SolveAssignment, PrefersGlobalOptimumOverGreedy) {
  // Greedy would take (0,0)=1 and then pay 100 for (1,1).
  Eigen::MatrixXd c(2, 2);
  c << 1, 2, 3, 100;
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{1, 0}));
}

// Observer 0 at the origin facing +y (yaw 90°); drones 1..3 around it; the
// filter has some relative uncertainty so costs are finite.
class Association : public ::testing::Test {
 protected:
  void SetUp() override {
    for (DroneId id = 0; id < 4; ++id) {
      filter.add_drone(id, 0.0);
      filter.propagate(id, 0.0, Eigen::Vector3d::Zero());
      filter.propagate(id, 1.0, Eigen::Vector3d(5, 0, 0));  // variance 0.02 m² in x, y
    }
    q_WO = Eigen::Quaterniond(Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitZ()));
    p_WT = {{1, Eigen::Vector3d(1.0, 2.0, 1.0)},
            {2, Eigen::Vector3d(-1.0, 2.5, 1.0)},
            {3, Eigen::Vector3d(0.0, 4.0, 1.5)}};
    for (const auto& [id, p] : p_WT) candidates.push_back({id, p});
    candidates.push_back({0, p_WO});  // the observer itself must be ignored
  }
  AnonymousDetection detection_of(DroneId id, const Eigen::Vector3d& error = Eigen::Vector3d::Zero()) const {
    AnonymousDetection d;
    d.p_OT_O = q_WO.conjugate() * (p_WT.at(id) + error - p_WO);
    d.N_O = 0.01 * Eigen::Matrix3d::Identity();
    return d;
  }
  static constexpr double kHalfPi = 1.5707963267948966;
  DriftFilter filter{DriftFilterParams{}};
  Eigen::Vector3d p_WO{0.0, 0.0, 1.0};
  Eigen::Quaterniond q_WO;
  std::map<DroneId, Eigen::Vector3d> p_WT;
  std::vector<AssociationCandidate> candidates;
};

TEST_F(Association, PicksTheRightPermutation) {
  const std::vector<AnonymousDetection> dets{detection_of(3, {0.05, 0, 0}), detection_of(1, {0, -0.05, 0}),
                                             detection_of(2)};
  const AssociationResult sut = associate(filter, 0, p_WO, q_WO, candidates, dets);
  ASSERT_EQ(sut.target.size(), 3u);
  EXPECT_EQ(sut.target[0], std::optional<DroneId>(3));
  EXPECT_EQ(sut.target[1], std::optional<DroneId>(1));
  EXPECT_EQ(sut.target[2], std::optional<DroneId>(2));
  EXPECT_EQ(sut.unassociated, 0u);
  EXPECT_NEAR(sut.mahalanobis_sq[2], 0.0, 1e-12);
}

TEST_F(Association, ResolvesAmbiguityJointly) {
  // Detection A sits between 1 and 2 but slightly nearer 1; detection B is
  // exactly at 1. Alone A would take 1; jointly A must take 2.
  const Eigen::Vector3d mid = 0.45 * p_WT.at(2) + 0.55 * p_WT.at(1);
  AnonymousDetection a;
  a.p_OT_O = q_WO.conjugate() * (mid - p_WO);
  a.N_O = 0.3 * Eigen::Matrix3d::Identity();
  const AssociationResult sut = associate(filter, 0, p_WO, q_WO, candidates, {a, detection_of(1)});
  EXPECT_EQ(sut.target[0], std::optional<DroneId>(2));
  EXPECT_EQ(sut.target[1], std::optional<DroneId>(1));
}

TEST_F(Association, DropsOutlierDetection) {
  const std::vector<AnonymousDetection> dets{detection_of(2), detection_of(1, {10.0, 0.0, 0.0})};
  const AssociationResult sut = associate(filter, 0, p_WO, q_WO, candidates, dets);
  EXPECT_EQ(sut.target[0], std::optional<DroneId>(2));
  EXPECT_FALSE(sut.target[1].has_value());
  EXPECT_TRUE(std::isnan(sut.mahalanobis_sq[1]));
  EXPECT_EQ(sut.unassociated, 1u);
}

TEST_F(Association, LeavesSurplusDetectionUnassociated) {
  // Two detections of drone 1, only one drone 1: one-to-one.
  const AssociationResult sut =
      associate(filter, 0, p_WO, q_WO, candidates, {detection_of(1), detection_of(1, {0.02, 0, 0})});
  EXPECT_EQ(sut.unassociated, 1u);
  EXPECT_EQ(sut.target[0], std::optional<DroneId>(1));
}

TEST_F(Association, NeverAssociatesTheObserverItself) {
  AnonymousDetection d;
  d.p_OT_O = Eigen::Vector3d::Zero();  // "sees" itself
  d.N_O = 0.01 * Eigen::Matrix3d::Identity();
  const AssociationResult sut = associate(filter, 0, p_WO, q_WO, candidates, {d});
  EXPECT_NE(sut.target[0], std::optional<DroneId>(0));
}

TEST_F(Association, IgnoresCandidatesUnknownToTheFilter) {
  candidates.push_back({42, Eigen::Vector3d(5, 5, 5)});
  AnonymousDetection d;
  d.p_OT_O = q_WO.conjugate() * (Eigen::Vector3d(5, 5, 5) - p_WO);
  d.N_O = 0.01 * Eigen::Matrix3d::Identity();
  const AssociationResult sut = associate(filter, 0, p_WO, q_WO, candidates, {d});
  EXPECT_FALSE(sut.target[0].has_value());
}

}  // namespace
}  // namespace swarmsight::estimation
