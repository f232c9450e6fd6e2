// Marker building: ellipsoid axes and orientation from the covariance, task arrows
// and their DELETE, formation lines, stale drones, bad input.
#include "swarmsight/viz/marker_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swarmsight::viz {
namespace {

namespace vm = visualization_msgs::msg;

swarmsight_msgs::msg::DroneState state(uint32_t id, double x, double y, double z = 1.0) {
  swarmsight_msgs::msg::DroneState s;
  s.drone_id(id);
  s.pose().position().x(x);
  s.pose().position().y(y);
  s.pose().position().z(z);
  s.pose().orientation().w(1.0);
  return s;
}

swarmsight_msgs::msg::DroneDrift drift(uint32_t id, const Eigen::Vector3d& d, const Eigen::Matrix3d& P) {
  swarmsight_msgs::msg::DroneDrift dd;
  dd.drone_id(id);
  dd.drift().x(d.x());
  dd.drift().y(d.y());
  dd.drift().z(d.z());
  for (int i = 0; i < 9; ++i) dd.covariance()[i] = P(i / 3, i % 3);
  return dd;
}

const vm::Marker* find(const vm::MarkerArray& a, const std::string& ns, int32_t id) {
  for (const auto& m : a.markers())
    if (m.ns() == ns && m.id() == id) return &m;
  return nullptr;
}

TEST(Ellipsoid, AxesAreSqrtChi2LambdaAlongTheEigenvectors) {
  // Covariance with eigenvalues 4, 1, 0.25 [m²], the largest axis rotated 30° about z.
  const double a = M_PI / 6;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d P = R * Eigen::Vector3d(4.0, 1.0, 0.25).asDiagonal() * R.transpose();
  Ellipsoid e;
  ASSERT_TRUE(confidence_ellipsoid(P, 7.815, &e));
  EXPECT_NEAR(e.semi_axes(0), std::sqrt(7.815 * 0.25), 1e-9);
  EXPECT_NEAR(e.semi_axes(1), std::sqrt(7.815 * 1.0), 1e-9);
  EXPECT_NEAR(e.semi_axes(2), std::sqrt(7.815 * 4.0), 1e-9);
  const Eigen::Matrix3d R_WE = e.q_WE.toRotationMatrix();
  EXPECT_NEAR(R_WE.determinant(), 1.0, 1e-9);
  // The longest axis (column 2) is the rotated x axis (up to sign), the shortest is z.
  EXPECT_NEAR(std::abs(R_WE.col(2).dot(R.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(R_WE.col(1).dot(R.col(1))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(R_WE.col(0).dot(Eigen::Vector3d::UnitZ())), 1.0, 1e-9);
  // Reconstructs P: R diag(axes²/χ²) Rᵀ.
  const Eigen::Vector3d lam = e.semi_axes.array().square() / 7.815;
  EXPECT_TRUE((R_WE * lam.asDiagonal() * R_WE.transpose()).isApprox(P, 1e-9));
}

TEST(Ellipsoid, RejectsNonFiniteAsymmetricAndIndefinite) {
  Ellipsoid e;
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  P(0, 1) = NAN;
  EXPECT_FALSE(confidence_ellipsoid(P, 7.815, &e));
  P = Eigen::Matrix3d::Identity();
  P(0, 1) = 0.5;
  EXPECT_FALSE(confidence_ellipsoid(P, 7.815, &e));
  P = Eigen::Vector3d(1.0, -0.5, 1.0).asDiagonal();
  EXPECT_FALSE(confidence_ellipsoid(P, 7.815, &e));
  EXPECT_TRUE(confidence_ellipsoid(Eigen::Matrix3d::Zero(), 7.815, &e));  // a perfectly known drone
}

TEST(MarkerBuilder, EllipsoidSitsAtTheCorrectedPositionWithDiameterScale) {
  MarkerBuilder b({});
  b.on_state(state(3, 10.0, 2.0), 100.0);
  swarmsight_msgs::msg::DriftEstimate e;
  e.drifts().push_back(drift(3, {0.5, -0.25, 0.0}, Eigen::Vector3d(0.09, 0.04, 0.01).asDiagonal()));
  ASSERT_EQ(b.on_drift(e), Input::kOk);
  const auto a = b.build(100.1);
  const auto* m = find(a, "swarmsight/ellipsoid", 3);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->type(), vm::Marker_Constants::SPHERE);
  EXPECT_EQ(m->header().frame_id(), "swarm/odom");
  EXPECT_DOUBLE_EQ(m->pose().position().x(), 9.5);  // p_vio - drift
  EXPECT_DOUBLE_EQ(m->pose().position().y(), 2.25);
  // Diameters 2 sqrt(χ² λ): eigenvalues ascending (z 0.01, y 0.04, x 0.09), so the marker's
  // axes are (z, y, x) of the world; the scales are the sorted diameters.
  EXPECT_NEAR(m->scale().x(), 2 * std::sqrt(7.815 * 0.01), 1e-9);
  EXPECT_NEAR(m->scale().y(), 2 * std::sqrt(7.815 * 0.04), 1e-9);
  EXPECT_NEAR(m->scale().z(), 2 * std::sqrt(7.815 * 0.09), 1e-9);
  const Eigen::Quaterniond q(m->pose().orientation().w(), m->pose().orientation().x(), m->pose().orientation().y(),
                             m->pose().orientation().z());
  // The marker's z axis (largest diameter) must lie along world x.
  EXPECT_NEAR(std::abs((q * Eigen::Vector3d::UnitZ()).x()), 1.0, 1e-9);
  EXPECT_EQ(m->lifetime().sec(), 1);
  const auto* label = find(a, "swarmsight/label", 3);
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->text(), "drone_3");
}

TEST(MarkerBuilder, TaskArrowUntilDoneThenOneDelete) {
  MarkerBuilder b({});
  b.on_state(state(1, 0.0, 0.0), 10.0);
  b.on_state(state(2, 2.0, 0.0), 10.0);
  swarmsight_msgs::msg::ObservationTask t;
  t.task_id(77);
  t.observer_id(1);
  t.target_id(2);
  t.turn_time(1.0);
  t.hold_time(1.5);
  b.on_task(t, 10.0);
  auto a = b.build(10.1);
  const auto* arrow = find(a, "swarmsight/task", 77);
  ASSERT_NE(arrow, nullptr);
  EXPECT_EQ(arrow->type(), vm::Marker_Constants::ARROW);
  EXPECT_EQ(arrow->action(), vm::Marker_Constants::ADD);
  ASSERT_EQ(arrow->points().size(), 2u);
  EXPECT_DOUBLE_EQ(arrow->points()[0].x(), 0.0);
  EXPECT_DOUBLE_EQ(arrow->points()[1].x(), 2.0);

  swarmsight_msgs::msg::TaskStatus accepted;
  accepted.task_id(77);
  accepted.status(swarmsight_msgs::msg::TaskStatus_Constants::ACCEPTED);
  b.on_task_status(accepted);
  EXPECT_EQ(find(b.build(10.2), "swarmsight/task", 77)->action(), vm::Marker_Constants::ADD);

  swarmsight_msgs::msg::TaskStatus done = accepted;
  done.status(swarmsight_msgs::msg::TaskStatus_Constants::DONE);
  b.on_task_status(done);
  a = b.build(10.3);
  const auto* del = find(a, "swarmsight/task", 77);
  ASSERT_NE(del, nullptr);
  EXPECT_EQ(del->action(), vm::Marker_Constants::DELETE);
  EXPECT_EQ(find(b.build(10.4), "swarmsight/task", 77), nullptr);  // only once
  EXPECT_EQ(b.open_tasks(), 0u);
  // The same task arriving late (reordered after its status) is not drawn again.
  b.on_task(t, 10.5);
  EXPECT_EQ(find(b.build(10.6), "swarmsight/task", 77), nullptr);
}

TEST(MarkerBuilder, TaskWithoutStatusTimesOut) {
  VizParams p;
  p.task_timeout_s = 1.0;
  MarkerBuilder b(p);
  b.on_state(state(1, 0.0, 0.0), 0.0);
  b.on_state(state(2, 1.0, 0.0), 0.0);
  swarmsight_msgs::msg::ObservationTask t;
  t.task_id(5);
  t.observer_id(1);
  t.target_id(2);
  t.turn_time(0.5);
  t.hold_time(0.5);
  b.on_task(t, 0.0);
  b.on_state(state(1, 0.0, 0.0), 1.9);
  b.on_state(state(2, 1.0, 0.0), 1.9);
  EXPECT_EQ(find(b.build(1.9), "swarmsight/task", 5)->action(), vm::Marker_Constants::ADD);
  EXPECT_EQ(find(b.build(2.1), "swarmsight/task", 5)->action(), vm::Marker_Constants::DELETE);
}

TEST(MarkerBuilder, FormationLinksCloseDronesAndSkipsStaleOnes) {
  MarkerBuilder b({});
  b.on_state(state(1, 0.0, 0.0), 5.0);
  b.on_state(state(2, 2.0, 0.0), 5.0);
  b.on_state(state(3, 4.0, 0.0), 5.0);
  b.on_state(state(4, 40.0, 0.0), 5.0);  // far away: no line
  auto a = b.build(5.1);
  const auto* f = find(a, "swarmsight/formation", 0);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->type(), vm::Marker_Constants::LINE_LIST);
  EXPECT_EQ(f->points().size(), 6u);  // (1,2) (1,3) (2,3): 4.0 m <= 4.5 m
  // Drone 4 goes silent: after stale_after_s it is not drawn at all.
  b.on_state(state(1, 0.0, 0.0), 6.5);
  b.on_state(state(2, 2.0, 0.0), 6.5);
  b.on_state(state(3, 4.0, 0.0), 6.5);
  a = b.build(6.6);
  EXPECT_EQ(find(a, "swarmsight/label", 4), nullptr);
  EXPECT_NE(find(a, "swarmsight/label", 3), nullptr);
}

TEST(MarkerBuilder, BadInputIsRejectedWhole) {
  MarkerBuilder b({});
  auto s = state(1, NAN, 0.0);
  EXPECT_EQ(b.on_state(s, 1.0), Input::kNonFinite);
  swarmsight_msgs::msg::DriftEstimate e;
  e.drifts().push_back(drift(1, {0, 0, 0}, Eigen::Matrix3d::Identity()));
  e.drifts().push_back(drift(2, {0, 0, 0}, -Eigen::Matrix3d::Identity()));
  EXPECT_EQ(b.on_drift(e), Input::kBadCovariance);
  b.on_state(state(1, 0.0, 0.0), 1.0);
  // Drone 1's part of the rejected estimate was not applied either.
  EXPECT_EQ(find(b.build(1.1), "swarmsight/ellipsoid", 1), nullptr);
  EXPECT_EQ(find(b.build(1.1), "swarmsight/label", 1)->text(), "drone_1 (no drift yet)");
}

TEST(VizParamsCheck, LifetimeShorterThanThePeriodIsAnError) {
  const YAML::Node n = YAML::Load("{rate_hz: 2, lifetime_s: 0.2}");
  EXPECT_THROW(params::load<VizParams>(n, "viz"), params::ParamError);
}

}  // namespace
}  // namespace swarmsight::viz
