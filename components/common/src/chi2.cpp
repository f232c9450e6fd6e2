#include "swarmsight/common/chi2.hpp"

#include <cmath>

#include "swarmsight/common/check.hpp"

namespace swarmsight {

double chi2_cdf(double x, int dof) {
  SWARMSIGHT_CHECK(dof >= 1 && dof <= 6, "chi2_cdf supports 1..6 degrees of freedom");
  if (x <= 0.0) return 0.0;
  // Regularised lower incomplete gamma P(k/2, x/2) in closed form:
  // even k: 1 - e^{-x/2} sum_{m<k/2} (x/2)^m / m!
  // odd k:  erf(sqrt(x/2)) - e^{-x/2} sum_{m=1}^{(k-1)/2} (x/2)^{m-1/2} / Gamma(m+1/2)
  const double h = 0.5 * x;
  if (dof % 2 == 0) {
    double term = 1.0, sum = 1.0;
    for (int m = 1; m < dof / 2; ++m) {
      term *= h / m;
      sum += term;
    }
    return 1.0 - std::exp(-h) * sum;
  }
  double sum = 0.0;
  double term = std::sqrt(h) / std::tgamma(1.5);  // m = 1
  for (int m = 1; m <= (dof - 1) / 2; ++m) {
    sum += term;
    term *= h / (m + 0.5);
  }
  return std::erf(std::sqrt(h)) - std::exp(-h) * sum;
}

double chi2_quantile(double p, int dof) {
  SWARMSIGHT_CHECK(p > 0.0 && p < 1.0, "chi2_quantile needs 0 < p < 1");
  double lo = 0.0, hi = 1.0;
  while (chi2_cdf(hi, dof) < p) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace swarmsight
