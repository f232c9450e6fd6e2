// Long version of the symmetry/PSD and dense-agreement checks (label
// "stress"; ctest -L stress). The default suite has short versions.
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "swarmsight/estimation/drift_filter.hpp"
#include "test_support.hpp"

namespace swarmsight::estimation {
namespace {

TEST(DriftFilterStress, StaysSymmetricPsdAndMatchesDenseOverLongRandomTrace) {
  test::TwinDriver d(DriftFilterParams{}, 2718);
  const int n = 20;
  for (DroneId id = 0; id < static_cast<DroneId>(n); ++id) d.add(id, 0.0);
  std::mt19937 rng(1);
  std::uniform_int_distribution<DroneId> pick(0, n - 1);
  for (int k = 0; k < 100000; ++k) {
    const DroneId i = pick(rng);
    DroneId j = pick(rng);
    if (j == i) j = (i + 1) % n;
    d.odometry(i);
    d.detect(i, j, k % 101 == 0);
    if (k % 10000 == 9999) {
      ASSERT_LT(test::max_abs_diff(d.sut.state(), d.ref.state()), 1e-9) << k;
      ASSERT_LT(test::max_abs_diff(d.sut.covariance(), d.ref.covariance()), 1e-9) << k;
    }
  }
  const Eigen::MatrixXd P = d.sut.covariance();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff());
}

}  // namespace
}  // namespace swarmsight::estimation
