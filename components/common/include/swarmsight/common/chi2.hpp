#pragma once
// Chi-square distribution helpers for gating and confidence ellipses.
namespace swarmsight {

/// CDF of the chi-square distribution with `dof` degrees of freedom at x >= 0.
/// Supports dof = 1..6 in closed form (that is all the filter and planner need).
/// Precondition: 1 <= dof <= 6.
double chi2_cdf(double x, int dof);

/// Quantile (inverse CDF): the x with chi2_cdf(x, dof) = p.
/// Precondition: 0 < p < 1, 1 <= dof <= 6. Accurate to ~1e-10 relative.
double chi2_quantile(double p, int dof);

}  // namespace swarmsight
