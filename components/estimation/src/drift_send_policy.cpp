#include "swarmsight/estimation/drift_send_policy.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsight::estimation {
namespace {
/// [m] σ = √tr P, the uncertainty whose change is news.
double sigma_of(const Eigen::Matrix3d& cov) { return std::sqrt(std::max(0.0, cov.trace())); }
}  // namespace

std::vector<std::size_t> DriftSendPolicy::select(const std::vector<Entry>& current, double t) {
  std::vector<std::size_t> out;
  out.reserve(current.size());
  for (std::size_t k = 0; k < current.size(); ++k) {
    const Entry& e = current[k];
    const double sigma = sigma_of(e.P);
    const auto it = sent_.find(e.id);
    bool send = it == sent_.end() || p_.tolerance_m <= 0.0;
    if (!send) {
      const Sent& s = it->second;
      // A NaN anywhere compares false below: listed, so the reader sees it
      // (the filter never holds one; the corrector would refuse it, counted).
      send = !((e.x - s.x).norm() <= p_.tolerance_m) || !(std::abs(sigma - s.sigma) <= p_.sigma_tolerance * s.sigma) ||
             !(t - s.t < p_.refresh_s) || t < s.t;
    }
    if (send) out.push_back(k);
  }
  if (!out.empty() && !p_.partial) {  // a complete message: every entry counts as sent
    out.resize(current.size());
    for (std::size_t k = 0; k < current.size(); ++k) out[k] = k;
  }
  for (const std::size_t k : out) {
    const Entry& e = current[k];
    sent_[e.id] = {e.x, sigma_of(e.P), t};
  }
  listed_ += out.size();
  skipped_ += current.size() - out.size();
  return out;
}

}  // namespace swarmsight::estimation
