#include "swarmsight/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "swarmsight/common/check.hpp"

namespace swarmsight::sim {

namespace {
double unordered_sum(const Positions& x, const Positions& x_hat) {
  SWARMSIGHT_CHECK(x.size() == x_hat.size(), "rpe: x and x_hat must have the same size");
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) sum += ((x[i] - x[j]) - (x_hat[i] - x_hat[j])).norm();
  return sum;
}
bool all_finite(const Positions& p) {
  for (const auto& v : p)
    if (!v.allFinite()) return false;
  return true;
}
}  // namespace

double rpe_paper(const Positions& x, const Positions& x_hat) { return 2.0 * unordered_sum(x, x_hat); }

double rpe_pair_mean(const Positions& x, const Positions& x_hat) {
  const std::size_t n = x.size();
  if (n < 2) return 0.0;
  return unordered_sum(x, x_hat) / (0.5 * static_cast<double>(n * (n - 1)));
}

double formation_error(const Positions& x, const Positions& offsets) {
  SWARMSIGHT_CHECK(x.size() == offsets.size(), "formation_error: sizes differ");
  if (x.empty()) return 0.0;
  Eigen::Vector3d cx = Eigen::Vector3d::Zero(), co = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    cx += x[i];
    co += offsets[i];
  }
  cx /= static_cast<double>(x.size());
  co /= static_cast<double>(x.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) sum += ((x[i] - cx) - (offsets[i] - co)).norm();
  return sum / static_cast<double>(x.size());
}

double min_separation(const Positions& x) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) best = std::min(best, (x[i] - x[j]).squaredNorm());
  return std::sqrt(best);
}

MetricsAccumulator::MetricsAccumulator(Positions offsets, double safety_radius, double drone_radius,
                                       const Forest* forest, bool keep_tracks)
    : offsets_(std::move(offsets)),
      safety_radius_(safety_radius),
      drone_radius_(drone_radius),
      forest_(forest),
      keep_tracks_(keep_tracks),
      min_sep_(std::numeric_limits<double>::infinity()) {
  const std::size_t n = offsets_.size();
  tracks_.resize(keep_tracks_ ? n : 0);
  sq_err_sum_.assign(n, 0.0);
  path_.assign(n, 0.0);
  pair_contact_.assign(n * (n > 0 ? n - 1 : 0) / 2, 0);
  tree_contact_.assign(n, 0);
}

AddResult MetricsAccumulator::add(double t, const Positions& x, const Positions& x_hat) {
  const std::size_t n = offsets_.size();
  if (x.size() != n || x_hat.size() != n) {
    ++counters_.wrong_size;
    return AddResult::kWrongSize;
  }
  if (!std::isfinite(t) || !all_finite(x) || !all_finite(x_hat)) {
    ++counters_.not_finite;
    return AddResult::kNotFinite;
  }
  if (!series_.empty() && !(t > last_t_)) {
    ++counters_.time_not_increasing;
    return AddResult::kTimeNotIncreasing;
  }
  if (series_.empty()) first_t_ = t;
  last_t_ = t;

  RpeSample s;
  s.t = t;
  const double pair_sum = unordered_sum(x, x_hat);
  s.rpe_paper = 2.0 * pair_sum;
  s.rpe_pair_mean = n >= 2 ? pair_sum / (0.5 * static_cast<double>(n * (n - 1))) : 0.0;
  s.formation_error = formation_error(x, offsets_);
  series_.push_back(s);
  rpe_sum_ += s.rpe_paper;
  rpe_max_ = std::max(rpe_max_, s.rpe_paper);
  pair_sum_ += s.rpe_pair_mean;
  form_sum_ += s.formation_error;
  form_max_ = std::max(form_max_, s.formation_error);

  // Collisions count as events: a pair (or a drone and the trees) entering
  // contact, so a long graze is one collision, not one per sample.
  std::size_t k = 0;
  const double r2 = safety_radius_ * safety_radius_;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j, ++k) {
      const double d2 = (x[i] - x[j]).squaredNorm();
      min_sep_ = std::min(min_sep_, d2);
      const char in = d2 < r2 ? 1 : 0;
      if (in && !pair_contact_[k]) ++pair_events_;
      pair_contact_[k] = in;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    sq_err_sum_[i] += (x[i] - x_hat[i]).squaredNorm();
    if (!last_x_.empty()) path_[i] += (x[i] - last_x_[i]).norm();
    if (forest_) {
      const char in = forest_->contact(x[i], drone_radius_) ? 1 : 0;
      if (in && !tree_contact_[i]) ++tree_events_;
      tree_contact_[i] = in;
    }
    if (keep_tracks_) tracks_[i].push_back({t, x[i], x_hat[i]});
  }
  last_x_ = x;
  return AddResult::kOk;
}

MetricsSummary MetricsAccumulator::summary() const {
  MetricsSummary m;
  const std::size_t n = offsets_.size();
  m.samples = series_.size();
  m.rmse_m.assign(n, 0.0);
  m.path_length_m = path_;
  m.min_separation_m = std::sqrt(min_sep_);
  m.collisions_drone_drone = pair_events_;
  m.collisions_drone_tree = tree_events_;
  if (series_.empty()) return m;
  const double count = static_cast<double>(series_.size());
  m.duration_s = last_t_ - first_t_;
  m.rpe_paper_final = series_.back().rpe_paper;
  m.rpe_paper_mean = rpe_sum_ / count;
  m.rpe_paper_max = rpe_max_;
  m.rpe_pair_mean_final = series_.back().rpe_pair_mean;
  m.rpe_pair_mean_mean = pair_sum_ / count;
  m.formation_error_m = form_sum_ / count;
  m.formation_error_max_m = form_max_;
  m.formation_error_final_m = series_.back().formation_error;
  for (std::size_t i = 0; i < n; ++i) m.rmse_m[i] = std::sqrt(sq_err_sum_[i] / count);
  return m;
}

}  // namespace swarmsight::sim
