#include "swarmsight/common/chi2.hpp"

#include <gtest/gtest.h>

namespace swarmsight {
namespace {

TEST(Chi2, QuantilesMatchTables) {
  // Values from standard chi-square tables.
  EXPECT_NEAR(chi2_quantile(0.95, 2), 5.991464547, 1e-8);
  EXPECT_NEAR(chi2_quantile(0.999, 3), 16.26623619, 1e-7);
  EXPECT_NEAR(chi2_quantile(0.95, 3), 7.814727903, 1e-8);
  EXPECT_NEAR(chi2_quantile(0.99, 1), 6.634896601, 1e-8);
  EXPECT_NEAR(chi2_quantile(0.5, 4), 3.356693980, 1e-8);
}

TEST(Chi2, CdfInvertsQuantile) {
  for (int k = 1; k <= 6; ++k)
    for (double p : {0.01, 0.3, 0.9, 0.9999}) EXPECT_NEAR(chi2_cdf(chi2_quantile(p, k), k), p, 1e-10);
}

}  // namespace
}  // namespace swarmsight
