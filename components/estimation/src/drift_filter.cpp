#include "swarmsight/estimation/drift_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "swarmsight/common/check.hpp"
#include "swarmsight/common/chi2.hpp"

namespace swarmsight::estimation {
namespace {

using Eigen::Index;

constexpr double kMinMeasurementVariance = 1e-8;  ///< [m²] σ = 0.1 mm
constexpr double kMaxMeasurementVariance = 1e4;   ///< [m²] σ = 100 m

// N must be a covariance a sensor can report: symmetric (to rounding), with
// every variance in [kMinMeasurementVariance, kMaxMeasurementVariance]
// (σ from 0.1 mm to 100 m). PSD alone let a peer's 5e-324 m² through, which
// collapses the filter's uncertainty along that axis, and a 1e300 m² axis,
// whose rotation into the world frame leaves the other variances below its
// rounding error. A 3×3 direct eigen-solve is a few hundred flops, negligible
// next to the O(n²) update.
bool is_covariance(const Eigen::Matrix3d& N) {
  if (!N.allFinite()) return false;
  const double scale = std::max(1.0, N.cwiseAbs().maxCoeff());
  if ((N - N.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(0.5 * (N + N.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() >= kMinMeasurementVariance &&
         es.eigenvalues().maxCoeff() <= kMaxMeasurementVariance;
}

}  // namespace

const char* to_string(UpdateOutcome o) {
  switch (o) {
    case UpdateOutcome::kOk:
      return "applied";
    case UpdateOutcome::kGated: return "gated";
    case UpdateOutcome::kInvalid: return "invalid";
    case UpdateOutcome::kUnknownDrone: return "unknown_drone";
    case UpdateOutcome::kSameDrone: return "same_drone";
  }
  return "?";
}

const char* to_string(PropagateOutcome o) {
  switch (o) {
    case PropagateOutcome::kOk:
      return "applied";
    case PropagateOutcome::kFirstOdometry: return "first_odometry";
    case PropagateOutcome::kInvalid: return "invalid";
    case PropagateOutcome::kNonIncreasingTime: return "non_increasing_time";
    case PropagateOutcome::kUnknownDrone: return "unknown_drone";
  }
  return "?";
}

bool DriftFilterCounters::operator==(const DriftFilterCounters& o) const {
  return updates_applied == o.updates_applied && updates_gated == o.updates_gated &&
         updates_invalid == o.updates_invalid && updates_unknown_drone == o.updates_unknown_drone &&
         updates_same_drone == o.updates_same_drone && propagations_applied == o.propagations_applied &&
         propagations_first == o.propagations_first && propagations_invalid == o.propagations_invalid &&
         propagations_non_increasing_time == o.propagations_non_increasing_time &&
         propagations_unknown_drone == o.propagations_unknown_drone;
}

DriftFilter::DriftFilter(const DriftFilterParams& params)
    : params_(params), gate_threshold_(chi2_quantile(params.gate_probability, 3)) {
  SWARMSIGHT_CHECK(params.gate_probability > 0.0 && params.gate_probability < 1.0,
                   "DriftFilterParams not validated: gate_probability");
}

// ---------------------------------------------------------------------------
// Membership
// ---------------------------------------------------------------------------

bool DriftFilter::add_drone(DroneId id, double initial_variance) {
  if (has_drone(id) || !(initial_variance >= 0.0) || !std::isfinite(initial_variance)) return false;
  const Index n3 = static_cast<Index>(3 * ids_.size());
  if (P_.rows() < n3 + 3) reserve(std::max<std::size_t>(2 * ids_.size(), ids_.size() + 1));
  // Nothing is known about the newcomer: zero cross-covariance (its column
  // of the upper triangle), drift 0.
  P_.block(0, n3, n3 + 3, 3).setZero();
  P_.block<3, 3>(n3, n3).diagonal().setConstant(initial_variance);
  x_.conservativeResize(n3 + 3);
  x_.tail<3>().setZero();
  index_[id] = ids_.size();
  ids_.push_back(id);
  last_.push_back(LastOdometry{});
  G_.resize(n3 + 3, 3);
  return true;
}

void DriftFilter::reserve(std::size_t n) {
  const Index cap = static_cast<Index>(3 * n);
  if (P_.rows() >= cap) return;
  const Index n3 = static_cast<Index>(3 * ids_.size());
  Eigen::MatrixXd P(cap, cap);  // only the used top-left block is ever read
  P.topLeftCorner(n3, n3) = P_.topLeftCorner(n3, n3);
  P_.swap(P);
}

bool DriftFilter::remove_drone(DroneId id) {
  const auto it = index_.find(id);
  if (it == index_.end()) return false;
  const std::size_t k = it->second;
  // Marginalising a Gaussian = dropping its rows and columns. Keeping the
  // order of the others keeps the stored triangle the upper one.
  std::vector<Index> keep;
  keep.reserve(3 * ids_.size());
  for (Index r = 0; r < static_cast<Index>(3 * ids_.size()); ++r)
    if (r / 3 != static_cast<Index>(k)) keep.push_back(r);
  const Eigen::MatrixXd P = P_(keep, keep);  // a copy: the view would alias
  const Eigen::VectorXd x = x_(keep);
  P_.topLeftCorner(P.rows(), P.cols()) = P;
  x_ = x;
  ids_.erase(ids_.begin() + static_cast<std::ptrdiff_t>(k));
  last_.erase(last_.begin() + static_cast<std::ptrdiff_t>(k));
  index_.clear();
  for (std::size_t a = 0; a < ids_.size(); ++a) index_[ids_[a]] = a;
  G_.resize(static_cast<Index>(3 * ids_.size()), 3);
  return true;
}

bool DriftFilter::reset_drone(DroneId id, const Eigen::Vector3d& d, double variance, double t,
                              const Eigen::Vector3d& p_WB_vio) {
  const auto it = index_.find(id);
  if (it == index_.end() || !d.allFinite() || !(variance >= 0.0) || !std::isfinite(variance) ||
      !std::isfinite(t) || !p_WB_vio.allFinite())
    return false;
  const Index n3 = static_cast<Index>(3 * ids_.size());
  const Index b = static_cast<Index>(3 * it->second);
  // The stored upper triangle: the block's column above it, its rows right of it.
  P_.block(0, b, b, 3).setZero();
  P_.block(b, b + 3, 3, n3 - b - 3).setZero();
  P_.block<3, 3>(b, b).setZero();
  P_.block<3, 3>(b, b).diagonal().setConstant(variance);
  x_.segment<3>(b) = d;
  // Propagation restarts at this odometry as at a first one: the travelled-
  // distance estimate (low-pass, anchor, warm-up) must not count the jump.
  last_[it->second] = LastOdometry{true, t, p_WB_vio, p_WB_vio, p_WB_vio, t};
  return true;
}

// ---------------------------------------------------------------------------
// Propagation
// ---------------------------------------------------------------------------

PropagateOutcome DriftFilter::propagate(DroneId id, double t, const Eigen::Vector3d& p_WB_vio) {
  if (!std::isfinite(t) || !p_WB_vio.allFinite()) {
    ++counters_.propagations_invalid;
    return PropagateOutcome::kInvalid;
  }
  const auto it = index_.find(id);
  if (it == index_.end()) {
    ++counters_.propagations_unknown_drone;
    return PropagateOutcome::kUnknownDrone;
  }
  LastOdometry& last = last_[it->second];
  if (!last.valid) {
    last = LastOdometry{true, t, p_WB_vio, p_WB_vio, p_WB_vio, t};
    ++counters_.propagations_first;
    return PropagateOutcome::kFirstOdometry;
  }
  if (!(t > last.t)) {
    ++counters_.propagations_non_increasing_time;
    return PropagateOutcome::kNonIncreasingTime;
  }
  // Q_i = diag(q_distance)·Δs + diag(q_time)·Δt: a random walk per metre and
  // per second. Δs must be the distance actually travelled: Σ|Δp| over raw
  // samples also sums the VIO's per-sample noise, ~2.5σ per sample whatever
  // the motion (at 200 Hz with σ = 2 cm, 100 m counts as ~900 m), so Q would
  // depend on the VIO rate and noise again. Two steps remove it
  // (docs/algorithms_drift_filter.md, "Propagation"):
  const double dt = t - last.t;
  auto next = last;  // the odometry state after this step, committed only if valid
  // 1. Low-pass s of the VIO position, ṡ = (p − s)/τ, discretised exactly for
  //    a position linear between samples (first-order hold), so the smoothed
  //    path of a straight flight does not depend on the sample rate; white
  //    noise is averaged over ~τ·rate samples.
  const double tau = params_.distance_smoothing_s;
  if (tau > 0.0) {
    // Exact solution over [t_prev, t] for p linear from p_prev to p:
    //   s ← φ s + (g − φ) p_prev + (1 − g) p,  φ = e^{−x}, g = (1 − e^{−x})/x, x = Δt/τ.
    // φ ≤ g ≤ 1, so this is a convex combination (no cancellation at tiny Δt).
    const double x = dt / tau;
    const double phi = std::exp(-x);
    const double g = -std::expm1(-x) / x;
    next.p_smoothed = phi * next.p_smoothed + (g - phi) * next.p_WB_vio + (1.0 - g) * p_WB_vio;
  } else {
    next.p_smoothed = p_WB_vio;
  }
  // 2. Count the smoothed path in chords of at least distance_step from an
  //    anchor: the residual noise of s (a few cm even at σ = 0.2 m) never
  //    leaves a ball of that radius at hover, so hover adds q_time only,
  //    while along a flight the chords telescope to the path length (a turn
  //    cuts a corner of at most distance_step). With τ = 0 and step 0 this is
  //    exactly the old per-sample |Δp|.
  //    For 3τ after the first odometry s still holds e^{−t/τ} of that single
  //    raw sample (≥ 5%), so an anchor there could be a whole σ off the mean
  //    and close one false chord at hover: until then the anchor follows s
  //    and nothing is counted (≤ 3τ·v of distance at a join in flight).
  const double chord = (next.p_smoothed - next.p_anchor).norm();
  double ds = 0.0;
  if (t - next.t_first < 3.0 * tau) {
    next.p_anchor = next.p_smoothed;
  } else if (chord >= params_.distance_step) {
    ds = chord;
    next.p_anchor = next.p_smoothed;
  }
  const Index b = static_cast<Index>(3 * it->second);
  // Finite inputs can still overflow (|Δp| of positions near 1e300, found by
  // tests/fuzz/leader_fusion_fuzz.cpp): an infinite P_ii would turn every
  // later update into NaN, so such a step is invalid and changes nothing
  // (neither P nor the smoothed path: `next` is committed only when valid).
  Eigen::Vector3d P_new;
  for (Index k = 0; k < 3; ++k) P_new[k] = P_(b + k, b + k) + params_.q_distance[k] * ds + params_.q_time[k] * dt;
  if (!P_new.allFinite() || !next.p_smoothed.allFinite()) {
    ++counters_.propagations_invalid;
    return PropagateOutcome::kInvalid;
  }
  for (Index k = 0; k < 3; ++k) P_(b + k, b + k) = P_new[k];
  last = next;
  last.t = t;
  last.p_WB_vio = p_WB_vio;
  ++counters_.propagations_applied;
  return PropagateOutcome::kOk;
}

// ---------------------------------------------------------------------------
// Update
// ---------------------------------------------------------------------------

std::optional<DriftFilter::Innovation> DriftFilter::innovation(const RelativeMeasurement& m) const {
  if (check(m) != UpdateOutcome::kOk) return std::nullopt;
  const auto ia = index_.find(m.observer);
  const auto ib = index_.find(m.target);
  const Eigen::Matrix3d R = m.q_WO_vio.normalized().toRotationMatrix();
  const Index a = static_cast<Index>(3 * ia->second);
  const Index b = static_cast<Index>(3 * ib->second);
  Innovation inn;
  const Eigen::Vector3d y = (m.p_WT_vio - m.p_WO_vio) - R * m.p_OT_O;
  inn.r = y - (x_.segment<3>(b) - x_.segment<3>(a));
  const Eigen::Matrix3d N = measurement_noise_W(m, R);
  inn.S = block_at(ia->second, ia->second) + block_at(ib->second, ib->second) -
          block_at(ia->second, ib->second) - block_at(ib->second, ia->second) + N;
  inn.S = 0.5 * (inn.S + inn.S.transpose()).eval();
  return inn;
}

Eigen::Matrix3d DriftFilter::measurement_noise_W(const RelativeMeasurement& m, const Eigen::Matrix3d& R) const {
  // y = (p_vio_j − p_vio_i) − R z_B: besides the detector's N_B, y carries
  // the white error of both VIO positions at the image time (independent,
  // so their covariances add) and of the observer's attitude: with
  // R = R̄ Exp(δθ), R z_B ≈ R̄ z_B + R̄ (δθ × z_B), whose covariance for
  // isotropic δθ ~ N(0, σ²I) is σ² (|z|² I − z̃ z̃ᵀ), z̃ = R z_B.
  Eigen::Matrix3d N = R * m.N_O * R.transpose();
  for (Index k = 0; k < 3; ++k) N(k, k) += 2.0 * params_.vio_position_noise[k] * params_.vio_position_noise[k];
  const double s2 = params_.vio_attitude_noise * params_.vio_attitude_noise;
  if (s2 > 0.0) {
    const Eigen::Vector3d z_W = R * m.p_OT_O;
    N += s2 * (z_W.squaredNorm() * Eigen::Matrix3d::Identity() - z_W * z_W.transpose());
  }
  return N;
}

UpdateOutcome DriftFilter::check(const RelativeMeasurement& m) const {
  const auto ia = index_.find(m.observer);
  const auto ib = index_.find(m.target);
  if (ia == index_.end() || ib == index_.end()) return UpdateOutcome::kUnknownDrone;
  if (ia->second == ib->second) return UpdateOutcome::kSameDrone;
  if (!m.p_WO_vio.allFinite() || !m.p_WT_vio.allFinite() || !m.p_OT_O.allFinite() ||
      !m.q_WO_vio.coeffs().allFinite() || m.q_WO_vio.norm() < 1e-6 || !is_covariance(m.N_O))
    return UpdateOutcome::kInvalid;
  return UpdateOutcome::kOk;  // i.e. "may be applied"
}

UpdateResult DriftFilter::update(const RelativeMeasurement& m) {
  UpdateResult res;
  res.outcome = check(m);
  switch (res.outcome) {
    case UpdateOutcome::kUnknownDrone: ++counters_.updates_unknown_drone; return res;
    case UpdateOutcome::kSameDrone: ++counters_.updates_same_drone; return res;
    case UpdateOutcome::kInvalid: ++counters_.updates_invalid; return res;
    default: break;
  }
  const auto ia = index_.find(m.observer);
  const auto ib = index_.find(m.target);
  const Index n3 = static_cast<Index>(3 * ids_.size());
  const Index a = static_cast<Index>(3 * ia->second);
  const Index b = static_cast<Index>(3 * ib->second);

  // Measurement model (paper, update step): z̃ = R_WB_i z_B predicts
  // p_true_j − p_true_i = (p_vio_j − d_j) − (p_vio_i − d_i), so
  // y = (p_vio_j − p_vio_i) − R z_B = H d + noise with H = [−I at i, +I at j].
  const Eigen::Matrix3d R = m.q_WO_vio.normalized().toRotationMatrix();
  const Eigen::Vector3d y = (m.p_WT_vio - m.p_WO_vio) - R * m.p_OT_O;
  const Eigen::Vector3d r = y - (x_.segment<3>(b) - x_.segment<3>(a));
  const Eigen::Matrix3d N = measurement_noise_W(m, R);

  // G = P Hᵀ = P_:,j − P_:,i (3n×3), read from the upper triangle: rows
  // 0..c of column c are stored in the column, rows below it in row c.
  for (Index k = 0; k < 3; ++k) {
    const Index cj = b + k;
    const Index ci = a + k;
    auto g = G_.col(k);
    g.head(cj + 1) = P_.col(cj).head(cj + 1);
    g.tail(n3 - cj - 1) = P_.row(cj).segment(cj + 1, n3 - cj - 1).transpose();
    g.head(ci + 1) -= P_.col(ci).head(ci + 1);
    g.tail(n3 - ci - 1) -= P_.row(ci).segment(ci + 1, n3 - ci - 1).transpose();
  }
  // S = H P Hᵀ + N_W = G_j − G_i + N_W.
  Eigen::Matrix3d S = G_.middleRows<3>(b) - G_.middleRows<3>(a) + N;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success || !S.allFinite()) {
    ++counters_.updates_invalid;
    res.outcome = UpdateOutcome::kInvalid;
    return res;
  }
  // With S = L Lᵀ: v = L⁻¹ r gives rᵀS⁻¹r = |v|², and W = G L⁻ᵀ gives
  // K r = G S⁻¹ r = W v and K (P_j,: − P_i,:) = G S⁻¹ Gᵀ = W Wᵀ.
  const Eigen::Vector3d v = llt.matrixL().solve(r);
  res.mahalanobis_sq = v.squaredNorm();
  if (!(res.mahalanobis_sq <= gate_threshold_)) {
    ++counters_.updates_gated;
    res.outcome = UpdateOutcome::kGated;
    return res;
  }
  const Eigen::Matrix3d L_inv = llt.matrixL().solve(Eigen::Matrix3d::Identity());
  // In place, G_ becomes W = G L⁻ᵀ: column k of W uses columns 0..k of G
  // (L⁻¹ is lower triangular), so overwrite from the last column down.
  G_.col(2) = G_.col(0) * L_inv(2, 0) + G_.col(1) * L_inv(2, 1) + G_.col(2) * L_inv(2, 2);
  G_.col(1) = G_.col(0) * L_inv(1, 0) + G_.col(1) * L_inv(1, 1);
  G_.col(0) *= L_inv(0, 0);
  const auto& W = G_;
  x_.noalias() += W * v;

  // P −= W Wᵀ on the upper triangle only: a symmetric rank-3 update,
  // (3n)²/2 fused multiply-adds per column of W.
  const auto w0 = W.col(0);
  const auto w1 = W.col(1);
  const auto w2 = W.col(2);
  for (Index c = 0; c < n3; ++c) {
    P_.col(c).head(c + 1) -= w0.head(c + 1) * w0[c] + w1.head(c + 1) * w1[c] + w2.head(c + 1) * w2[c];
  }
  // Guard: the standard-form update can leave a variance that should be 0
  // (e.g. a drone that joined with variance 0) at −1e-18. Clamp such rounding
  // only; a real negative variance would be a bug (checked in tests).
  for (Index c = 0; c < n3; ++c)
    if (P_(c, c) < 0.0) P_(c, c) = 0.0;

  ++counters_.updates_applied;
  res.outcome = UpdateOutcome::kOk;
  return res;
}

// ---------------------------------------------------------------------------
// Accessors
// ---------------------------------------------------------------------------

Eigen::Matrix3d DriftFilter::block_at(std::size_t a, std::size_t b) const {
  const Index r0 = static_cast<Index>(3 * a);
  const Index c0 = static_cast<Index>(3 * b);
  Eigen::Matrix3d B;
  for (Index r = 0; r < 3; ++r)
    for (Index c = 0; c < 3; ++c) B(r, c) = p_at(r0 + r, c0 + c);
  return B;
}

std::optional<std::size_t> DriftFilter::index_of(DroneId id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::optional<Eigen::Vector3d> DriftFilter::drift(DroneId id) const {
  const auto k = index_of(id);
  if (!k) return std::nullopt;
  return Eigen::Vector3d(x_.segment<3>(static_cast<Index>(3 * *k)));
}

std::optional<Eigen::Matrix3d> DriftFilter::drift_covariance(DroneId id) const {
  const auto k = index_of(id);
  if (!k) return std::nullopt;
  return block_at(*k, *k);
}

std::optional<Eigen::Matrix3d> DriftFilter::cross_covariance(DroneId i, DroneId j) const {
  const auto a = index_of(i);
  const auto b = index_of(j);
  if (!a || !b) return std::nullopt;
  return block_at(*a, *b);
}

std::optional<Eigen::Matrix3d> DriftFilter::relative_covariance(DroneId i, DroneId j) const {
  const auto a = index_of(i);
  const auto b = index_of(j);
  if (!a || !b) return std::nullopt;
  const Eigen::Matrix3d C = block_at(*a, *a) + block_at(*b, *b) - block_at(*a, *b) - block_at(*b, *a);
  return Eigen::Matrix3d(0.5 * (C + C.transpose()));
}

std::optional<double> DriftFilter::relative_trace(DroneId i, DroneId j) const {
  const auto C = relative_covariance(i, j);
  if (!C) return std::nullopt;
  return C->trace();
}

std::optional<Eigen::Vector3d> DriftFilter::corrected_position(DroneId id,
                                                               const Eigen::Vector3d& p_WB_vio) const {
  const auto d = drift(id);
  if (!d) return std::nullopt;
  return Eigen::Vector3d(p_WB_vio - *d);
}

std::optional<LastOdometry> DriftFilter::last_odometry(DroneId id) const {
  const auto k = index_of(id);
  if (!k) return std::nullopt;
  return last_[*k];
}

Eigen::MatrixXd DriftFilter::covariance() const {
  const Index n3 = static_cast<Index>(3 * ids_.size());
  Eigen::MatrixXd P = P_.topLeftCorner(n3, n3).selfadjointView<Eigen::Upper>();
  return P;
}

// ---------------------------------------------------------------------------
// Snapshots
// ---------------------------------------------------------------------------

DriftFilterSnapshot DriftFilter::export_snapshot() const {
  DriftFilterSnapshot s;
  s.drone_ids = ids_;
  s.drift.assign(x_.data(), x_.data() + x_.size());
  const Index n3 = static_cast<Index>(3 * ids_.size());
  s.covariance_upper.reserve(static_cast<std::size_t>(n3 * (n3 + 1) / 2));
  for (Index r = 0; r < n3; ++r)
    for (Index c = r; c < n3; ++c) s.covariance_upper.push_back(P_(r, c));
  s.last_odometry = last_;
  s.counters = counters_;
  return s;
}

common::Status DriftFilter::import_snapshot(const DriftFilterSnapshot& s) {
  const std::size_t n = s.drone_ids.size();
  const std::size_t n3 = 3 * n;
  auto fail = [](const std::string& what) {
    return common::Status::error("invalid_snapshot", "filter snapshot refused: " + what);
  };
  std::unordered_set<DroneId> seen;
  for (DroneId id : s.drone_ids)
    if (!seen.insert(id).second) return fail("drone id " + std::to_string(id) + " appears twice");
  if (s.drift.size() != n3)
    return fail("drift has " + std::to_string(s.drift.size()) + " numbers, expected 3 x " +
                std::to_string(n) + " drones = " + std::to_string(n3));
  if (s.covariance_upper.size() != n3 * (n3 + 1) / 2)
    return fail("covariance_upper has " + std::to_string(s.covariance_upper.size()) +
                " numbers, expected 3n(3n+1)/2 = " + std::to_string(n3 * (n3 + 1) / 2));
  if (s.last_odometry.size() != n)
    return fail("last_odometry has " + std::to_string(s.last_odometry.size()) + " entries, expected " +
                std::to_string(n));
  for (std::size_t k = 0; k < n3; ++k)
    if (!std::isfinite(s.drift[k])) return fail("drift[" + std::to_string(k) + "] is not finite");
  for (std::size_t k = 0; k < s.covariance_upper.size(); ++k)
    if (!std::isfinite(s.covariance_upper[k]))
      return fail("covariance_upper[" + std::to_string(k) + "] is not finite");
  for (std::size_t k = 0; k < n; ++k) {
    const LastOdometry& o = s.last_odometry[k];
    if (o.valid && (!std::isfinite(o.t) || !o.p_WB_vio.allFinite() || !o.p_smoothed.allFinite() ||
                    !o.p_anchor.allFinite() || std::isnan(o.t_first) || o.t_first > o.t))
      return fail("last_odometry of drone " + std::to_string(s.drone_ids[k]) + " is not finite");
  }
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(static_cast<Index>(n3), static_cast<Index>(n3));
  std::size_t k = 0;
  for (Index r = 0; r < static_cast<Index>(n3); ++r)
    for (Index c = r; c < static_cast<Index>(n3); ++c) P(r, c) = s.covariance_upper[k++];
  // Necessary conditions for PSD that cost O(n²): non-negative variances and
  // |P_rc| <= sqrt(P_rr P_cc) (Cauchy–Schwarz). A full eigen-check would be
  // O(n³), seconds at n = 1000.
  for (Index r = 0; r < static_cast<Index>(n3); ++r)
    if (P(r, r) < 0.0) return fail("covariance diagonal " + std::to_string(r) + " is negative");
  for (Index c = 0; c < static_cast<Index>(n3); ++c)
    for (Index r = 0; r < c; ++r) {
      const double bound = std::sqrt(P(r, r) * P(c, c));
      if (std::abs(P(r, c)) > bound * (1.0 + 1e-9) + 1e-12) {
        std::ostringstream msg;
        msg << "covariance (" << r << ", " << c << ") = " << P(r, c)
            << " exceeds sqrt of the variances (" << bound << "): not positive semi-definite";
        return fail(msg.str());
      }
    }
  ids_ = s.drone_ids;
  index_.clear();
  for (std::size_t a = 0; a < n; ++a) index_[ids_[a]] = a;
  last_ = s.last_odometry;
  x_ = Eigen::Map<const Eigen::VectorXd>(s.drift.data(), static_cast<Index>(n3));
  P_.swap(P);
  G_.resize(static_cast<Index>(n3), 3);
  counters_ = s.counters;
  return {};
}

}  // namespace swarmsight::estimation
