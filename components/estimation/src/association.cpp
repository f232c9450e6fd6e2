#include "swarmsight/estimation/association.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "swarmsight/common/check.hpp"

namespace swarmsight::estimation {

std::vector<int> solve_assignment(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows());
  const int m = static_cast<int>(cost.cols());
  SWARMSIGHT_CHECK(n <= m, "solve_assignment needs rows <= cols");
  if (n == 0) return {};
  // 1-based arrays; column 0 is the virtual start of each augmenting path.
  // u, v are the dual potentials: u[i] + v[j] <= cost(i, j) throughout, with
  // equality on matched pairs, which proves optimality at the end.
  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> match(m + 1, 0), way(m + 1, 0);  // match[j] = row matched to column j
  for (int i = 1; i <= n; ++i) {
    match[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, kInf);
    std::vector<char> used(m + 1, false);
    do {
      used[j0] = true;
      const int i0 = match[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[match[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (match[j0] != 0);
    do {  // flip the augmenting path
      const int j1 = way[j0];
      match[j0] = match[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j)
    if (match[j] != 0) col_of_row[match[j] - 1] = j - 1;
  return col_of_row;
}

AssociationResult associate(const DriftFilter& filter, DroneId observer, const Eigen::Vector3d& p_WO_vio,
                            const Eigen::Quaterniond& q_WO_vio,
                            const std::vector<AssociationCandidate>& candidates,
                            const std::vector<AnonymousDetection>& detections) {
  AssociationResult res;
  const std::size_t nd = detections.size();
  res.target.assign(nd, std::nullopt);
  res.mahalanobis_sq.assign(nd, std::numeric_limits<double>::quiet_NaN());
  std::vector<AssociationCandidate> cands;
  for (const auto& c : candidates)
    if (c.id != observer && filter.has_drone(c.id)) cands.push_back(c);
  const std::size_t nc = cands.size();
  const double gate = filter.gate_threshold();
  // A forbidden pair costs more than leaving every detection unassociated,
  // so the solver never picks it while an "unassociated" column is free.
  const double kForbidden = 1e6 * (gate + 1.0) * static_cast<double>(nd + 1);

  // Columns: candidates, then one "unassociated" column per detection.
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(nd),
                                                   static_cast<Eigen::Index>(nc + nd), kForbidden);
  Eigen::MatrixXd d2 = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(nd),
                                                 static_cast<Eigen::Index>(nc),
                                                 std::numeric_limits<double>::quiet_NaN());
  RelativeMeasurement m;
  m.observer = observer;
  m.p_WO_vio = p_WO_vio;
  m.q_WO_vio = q_WO_vio;
  for (std::size_t r = 0; r < nd; ++r) {
    m.p_OT_O = detections[r].p_OT_O;
    m.N_O = detections[r].N_O;
    for (std::size_t c = 0; c < nc; ++c) {
      m.target = cands[c].id;
      m.p_WT_vio = cands[c].p_WT_vio;
      const auto inn = filter.innovation(m);
      if (!inn) continue;  // invalid data: stays forbidden
      const Eigen::LLT<Eigen::Matrix3d> llt(inn->S);
      if (llt.info() != Eigen::Success) continue;
      const double q = llt.matrixL().solve(inn->r).squaredNorm();
      d2(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = q;
      if (q <= gate) cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = q;
    }
    cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(nc + r)) = gate;
  }
  const std::vector<int> col = solve_assignment(cost);
  for (std::size_t r = 0; r < nd; ++r) {
    const int c = col[r];
    if (c >= 0 && static_cast<std::size_t>(c) < nc &&
        cost(static_cast<Eigen::Index>(r), c) < kForbidden) {
      res.target[r] = cands[static_cast<std::size_t>(c)].id;
      res.mahalanobis_sq[r] = d2(static_cast<Eigen::Index>(r), c);
    } else {
      ++res.unassociated;
    }
  }
  return res;
}

}  // namespace swarmsight::estimation
