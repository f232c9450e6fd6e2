#include "swarmsight/viz/marker_builder.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

namespace swarmsight::viz {

namespace vm = visualization_msgs::msg;

namespace {
builtin_interfaces::msg::Time msg_time(double t) {
  builtin_interfaces::msg::Time m;
  const double s = std::floor(t);
  m.sec(static_cast<int32_t>(s));
  m.nanosec(static_cast<uint32_t>(std::min(999999999.0, std::round((t - s) * 1e9))));
  return m;
}
builtin_interfaces::msg::Duration msg_duration(double t) {
  builtin_interfaces::msg::Duration m;
  const double s = std::floor(t);
  m.sec(static_cast<int32_t>(s));
  m.nanosec(static_cast<uint32_t>(std::min(999999999.0, std::round((t - s) * 1e9))));
  return m;
}
geometry_msgs::msg::Point point(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Point p;
  p.x(v.x());
  p.y(v.y());
  p.z(v.z());
  return p;
}
std_msgs::msg::ColorRGBA color(float r, float g, float b, float a) {
  std_msgs::msg::ColorRGBA c;
  c.r(r);
  c.g(g);
  c.b(b);
  c.a(a);
  return c;
}
}  // namespace

const char* to_string(Input i) {
  switch (i) {
    case Input::kOk:
      return "accepted";
    case Input::kNonFinite:
      return "non_finite";
    case Input::kBadCovariance:
      return "bad_covariance";
    case Input::kStale:
      return "stale";
  }
  return "?";
}

bool confidence_ellipsoid(const Eigen::Matrix3d& P, double chi2, Ellipsoid* out) {
  if (!P.allFinite()) return false;
  const double scale = std::max(1e-12, P.cwiseAbs().maxCoeff());
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-6 * scale) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(P);
  if (es.info() != Eigen::Success) return false;
  Eigen::Vector3d lambda = es.eigenvalues();
  // Tiny negative eigenvalues are round-off of a PSD matrix; a clearly negative one is not a covariance.
  if (lambda.minCoeff() < -1e-9 * scale) return false;
  lambda = lambda.cwiseMax(0.0);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);  // a rotation, not a reflection
  out->semi_axes = (chi2 * lambda).cwiseSqrt();
  out->q_WE = Eigen::Quaterniond(R).normalized();
  return true;
}

Input MarkerBuilder::on_state(const swarmsight_msgs::msg::DroneState& s, double now) {
  const auto& p = s.pose().position();
  const Eigen::Vector3d v(p.x(), p.y(), p.z());
  if (!v.allFinite()) return Input::kNonFinite;
  auto& d = drones_[s.drone_id()];
  d.p_vio = v;
  d.stamp = now;
  return Input::kOk;
}

Input MarkerBuilder::on_drift(const swarmsight_msgs::msg::DriftEstimate& e) {
  // Validate the whole estimate first: half an estimate applied would mix two filters' states.
  for (const auto& dd : e.drifts()) {
    const Eigen::Vector3d drift(dd.drift().x(), dd.drift().y(), dd.drift().z());
    Eigen::Matrix3d P;
    for (int i = 0; i < 9; ++i) P(i / 3, i % 3) = dd.covariance()[i];
    if (!drift.allFinite() || !P.allFinite()) return Input::kNonFinite;
    Ellipsoid tmp;
    if (!confidence_ellipsoid(P, p_.chi2, &tmp)) return Input::kBadCovariance;
  }
  for (const auto& dd : e.drifts()) {
    auto& d = drones_[dd.drone_id()];
    d.have_drift = true;
    d.drift = {dd.drift().x(), dd.drift().y(), dd.drift().z()};
    for (int i = 0; i < 9; ++i) d.cov(i / 3, i % 3) = dd.covariance()[i];
  }
  return Input::kOk;
}

void MarkerBuilder::on_task(const swarmsight_msgs::msg::ObservationTask& t, double now) {
  if (finished_ids_.count(t.task_id())) return;  // its status came first (reordering): never drawn
  auto& task = tasks_[t.task_id()];
  task.observer = t.observer_id();
  task.target = t.target_id();
  const double span = std::max(0.0, t.turn_time()) + std::max(0.0, t.hold_time());
  task.deadline = now + (std::isfinite(span) ? span : 0.0) + p_.task_timeout_s;
}

void MarkerBuilder::on_task_status(const swarmsight_msgs::msg::TaskStatus& s) {
  if (s.status() == swarmsight_msgs::msg::TaskStatus_Constants::ACCEPTED) return;
  // DONE, REJECTED, ABORTED: the arrow goes (one DELETE in the next build).
  auto it = tasks_.find(s.task_id());
  if (it != tasks_.end()) it->second.finished = true;
  finished_ids_.insert(s.task_id());
  while (finished_ids_.size() > kFinishedMemory) finished_ids_.erase(finished_ids_.begin());
}

size_t MarkerBuilder::open_tasks() const {
  size_t n = 0;
  for (const auto& [id, t] : tasks_) n += t.finished ? 0 : 1;
  return n;
}

vm::Marker MarkerBuilder::base(const std::string& ns, int32_t id, double now) const {
  vm::Marker m;
  m.header().frame_id(p_.frame_id);
  m.header().stamp(msg_time(now));
  m.ns(ns);
  m.id(id);
  m.action(vm::Marker_Constants::ADD);
  m.pose().orientation().w(1.0);
  m.lifetime(msg_duration(p_.lifetime_s));
  return m;
}

vm::MarkerArray MarkerBuilder::build(double now) {
  vm::MarkerArray out;
  std::vector<std::pair<uint32_t, Eigen::Vector3d>> live;
  for (const auto& [id, d] : drones_) {
    if (d.stamp <= 0.0 || now - d.stamp > p_.stale_after_s) continue;  // never seen or gone silent
    const Eigen::Vector3d c = d.corrected();
    live.emplace_back(id, c);
    if (d.have_drift) {
      Ellipsoid e;
      if (confidence_ellipsoid(d.cov, p_.chi2, &e)) {
        auto m = base("swarmsight/ellipsoid", static_cast<int32_t>(id), now);
        m.type(vm::Marker_Constants::SPHERE);
        m.pose().position(point(c));
        m.pose().orientation().w(e.q_WE.w());
        m.pose().orientation().x(e.q_WE.x());
        m.pose().orientation().y(e.q_WE.y());
        m.pose().orientation().z(e.q_WE.z());
        // SPHERE scale is the full diameter along each axis; keep a visible minimum.
        m.scale().x(std::max(0.01, 2.0 * e.semi_axes.x()));
        m.scale().y(std::max(0.01, 2.0 * e.semi_axes.y()));
        m.scale().z(std::max(0.01, 2.0 * e.semi_axes.z()));
        m.color(color(0.2f, 0.6f, 1.0f, 0.35f));
        out.markers().push_back(std::move(m));
      }
    }
    auto t = base("swarmsight/label", static_cast<int32_t>(id), now);
    t.type(vm::Marker_Constants::TEXT_VIEW_FACING);
    t.pose().position(point(c + Eigen::Vector3d(0, 0, p_.label_height)));
    t.scale().z(0.3);
    t.color(color(1.0f, 1.0f, 1.0f, 1.0f));
    t.text("drone_" + std::to_string(id) + (d.have_drift ? "" : " (no drift yet)"));
    out.markers().push_back(std::move(t));
  }

  auto pos_of = [&](uint32_t id, Eigen::Vector3d* p) {
    for (const auto& [i, c] : live)
      if (i == id) {
        *p = c;
        return true;
      }
    return false;
  };
  for (auto it = tasks_.begin(); it != tasks_.end();) {
    const Task& task = it->second;
    if (task.finished || now > task.deadline) {
      // One DELETE, then forget the task.
      auto m = base("swarmsight/task", task_marker_id(it->first), now);
      m.action(vm::Marker_Constants::DELETE);
      out.markers().push_back(std::move(m));
      it = tasks_.erase(it);
      continue;
    }
    Eigen::Vector3d a, b;
    if (pos_of(task.observer, &a) && pos_of(task.target, &b)) {
      auto m = base("swarmsight/task", task_marker_id(it->first), now);
      m.type(vm::Marker_Constants::ARROW);
      m.points().push_back(point(a));
      m.points().push_back(point(b));
      m.scale().x(0.05);  // shaft diameter
      m.scale().y(0.12);  // head diameter
      m.scale().z(0.2);   // head length
      m.color(color(1.0f, 0.5f, 0.0f, 0.9f));
      out.markers().push_back(std::move(m));
    }
    ++it;
  }

  auto lines = base("swarmsight/formation", 0, now);
  lines.type(vm::Marker_Constants::LINE_LIST);
  lines.scale().x(0.03);  // line width
  lines.color(color(0.6f, 0.6f, 0.6f, 0.8f));
  for (size_t i = 0; i < live.size(); ++i)
    for (size_t j = i + 1; j < live.size(); ++j)
      if ((live[i].second - live[j].second).norm() <= p_.link_range) {
        lines.points().push_back(point(live[i].second));
        lines.points().push_back(point(live[j].second));
      }
  if (!lines.points().empty()) out.markers().push_back(std::move(lines));
  return out;
}

}  // namespace swarmsight::viz
