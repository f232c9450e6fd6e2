// localization_corrector: this drone's corrected odometry (paper section IV).
//
// One port per line, as ports_docs_test reads it:
// clang-format off
//   @component localization_corrector
//   in:  ~/vio/odometry  nav_msgs/Odometry              [sensor]
//   in:  /swarm/drift    swarmsight_msgs/DriftEstimate  [reliable_state]
//   out: ~/odometry      nav_msgs/Odometry              [viz]   corrected, with covariance
//   out: /tf             tf2_msgs/TFMessage             [tf]    swarm/odom -> ~/odom (drift), ~/odom -> ~/base_link (VIO)
//   out: /tf_static      tf2_msgs/TFMessage             [tf_static]  base_link -> camera_link -> camera_optical_frame
//   uses: leader_election.leader  election::ElectedLeader  (blackboard; drift only from the elected leader, if present)
//   @endcomponent
// clang-format on
//
// Every VIO odometry is republished (decimated to `max_rate_hz`) with its
// position corrected by the latest drift of this drone, p = p_vio − d̂, and the
// drift covariance added to the pose covariance's xyz block. frame_id is
// "swarm/odom" (the corrected pose is in the swarm frame), child_frame_id
// "drone_<id>/base_link". Before the first drift estimate the VIO is passed
// through (d̂ = 0) and counted.
//
// The frame tree (tf_frames.hpp): the VIO pose as drone_<id>/odom -> base_link
// (decimated to `tf_max_rate_hz`, stamped with the VIO stamp), the drift as
// swarm/odom -> drone_<id>/odom = (I, −d̂) on the same stamps whenever the drift
// used changes and at least every `tf_drift_period_s` (DriftTfSchedule), so a tf
// lookup at a corrected odometry's stamp gives exactly that odometry; the camera
// mount once on /tf_static (transient local: late joiners get it).
#include <array>
#include <cmath>
#include <cstdio>

#include "swarmsight/common/latency_trace.hpp"
#include "swarmsight/correction/corrector.hpp"
#include "swarmsight/correction/localization_corrector_params.hpp"
#include "swarmsight/correction/tf_frames.hpp"
#include "swarmsight/election/elected_leader.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

using correction::LocalizationCorrectorParams;  // include/swarmsight/correction/localization_corrector_params.hpp

namespace {
geometry_msgs::msg::TransformStamped to_msg(const correction::FrameTransform& x) {
  geometry_msgs::msg::TransformStamped m;
  m.header().stamp(to_msg_time(x.stamp));
  m.header().frame_id(x.parent);
  m.child_frame_id(x.child);
  m.transform().translation().x(x.p_PC.x());
  m.transform().translation().y(x.p_PC.y());
  m.transform().translation().z(x.p_PC.z());
  m.transform().rotation().x(x.q_PC.x());
  m.transform().rotation().y(x.q_PC.y());
  m.transform().rotation().z(x.q_PC.z());
  m.transform().rotation().w(x.q_PC.w());
  return m;
}
}  // namespace

/// [s] how far a VIO stamp may be ahead of the container's clock.
constexpr double kMaxFutureS = 1.0;

class LocalizationCorrector : public Component {
 public:
  explicit LocalizationCorrector(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<LocalizationCorrectorParams>();
    tf_gate_ = correction::RateGate(params_.tf_max_rate_hz);
    drift_schedule_ = correction::DriftTfSchedule(params_.tf_drift_period_s);
    latency_trace_ = common::LatencyTrace(params_.latency_trace, drone_id(), "latency_trace",
                                          "leader_id,term,seq,received_time_s,lists_this_drone");
    out_ = create_publisher<nav_msgs::msg::Odometry>(topics::kOdometry, QosPreset::kViz);
    if (params_.tf) {
      tf_ = create_publisher<tf2_msgs::msg::TFMessage>(topics::kTf, QosPreset::kTf);
      tf_static_ = create_publisher<tf2_msgs::msg::TFMessage>(topics::kTfStatic, QosPreset::kTfStatic);
      // All static transforms of this writer in one message (keep last 1, as tf2_ros).
      tf2_msgs::msg::TFMessage st;
      const perception::CameraMount mount;
      const Eigen::Vector3d p_BC(params_.p_BC[0], params_.p_BC[1], params_.p_BC[2]);
      for (const auto& x : correction::camera_static_transforms(drone_id(), p_BC, mount.R_BC, now()))
        st.transforms().push_back(to_msg(x));
      tf_static_->publish(st);
    }
    vio_ = create_subscription<nav_msgs::msg::Odometry>(
        topics::kVioOdometry, QosPreset::kSensor,
        [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_vio(m); });
    drift_ = create_subscription<swarmsight_msgs::msg::DriftEstimate>(
        topics::kDrift, QosPreset::kReliableState,
        [this](const swarmsight_msgs::msg::DriftEstimate& m, const MessageInfo& info) {
          const double received = common::LatencyTrace::wall_now();
          if (!sent_by_drone(info, m.leader_id()))
            return drop("drift_sender_mismatch", "drift estimate of leader " + std::to_string(m.leader_id()) +
                                                     " from participant " + info.sender_text());
          std::optional<uint32_t> followed;
          if (!from_elected_leader(m.leader_id(), followed))
            return drop("drift_not_from_elected_leader", "drift estimate of drone " + std::to_string(m.leader_id()) +
                                                             ", which this container's election does not follow");
          on_drift(m, followed);
          if (latency_trace_.on()) trace(m, received);
        });
    uses_shared(election::kElectedLeader, "election::ElectedLeader");
  }

  std::string summary() const override {
    return "published " + std::to_string(out_->published()) + " corrected odometries, " +
           std::to_string(drifts_accepted_) + " drift estimates applied" +
           (corrector_.has_drift() ? "" : " (no drift estimate yet: VIO passed through)");
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    std::vector<std::pair<std::string, uint64_t>> c{{"published", out_->published()},
                                                    {"drifts_accepted", drifts_accepted_},
                                                    {"drifts_for_others", drifts_for_others_},
                                                    {"tf_published", tf_ ? tf_->published() : 0}};
    if (latency_trace_.on()) c.emplace_back("latency_trace_dropped", latency_trace_.lines_dropped());
    return c;
  }

 private:
  /// With a leader_election in this container, only its leader's estimates
  /// count (a drone that is not the leader cannot capture the correction with
  /// a higher seq, docs/security.md); without one (a corrector alone), all do.
  /// `followed`: the elected leader, for the corrector's order (leader_order.hpp).
  bool from_elected_leader(uint32_t id, std::optional<uint32_t>& followed) {
    if (!elected_) elected_ = blackboard().get<election::ElectedLeader>(election::kElectedLeader);
    if (!elected_) return true;
    followed = elected_->get().id;
    return followed && *followed == id;
  }

  void trace(const swarmsight_msgs::msg::DriftEstimate& m, double received) {
    bool listed = false;
    for (const auto& d : m.drifts()) listed = listed || d.drone_id() == drone_id();
    char line[160];
    std::snprintf(line, sizeof(line), "%u,%llu,%llu,%.6f,%d", m.leader_id(),
                  static_cast<unsigned long long>(m.leader_term()), static_cast<unsigned long long>(m.seq()), received,
                  listed ? 1 : 0);
    if (const auto msg = latency_trace_.first_drop_message(latency_trace_.line(line))) log()->warn("{}", *msg);
  }

  void on_drift(const swarmsight_msgs::msg::DriftEstimate& m, std::optional<uint32_t> followed) {
    for (const auto& d : m.drifts()) {
      if (d.drone_id() != drone_id()) continue;
      correction::DriftSample s;
      s.leader_id = m.leader_id();
      s.leader_term = m.leader_term();
      s.seq = m.seq();
      s.stamp = from_msg_time(m.header().stamp());
      s.drift = {d.drift().x(), d.drift().y(), d.drift().z()};
      for (int i = 0; i < 9; ++i) s.covariance(i / 3, i % 3) = d.covariance()[i];
      const auto v = corrector_.offer(s, now(), followed);
      if (v == correction::DriftVerdict::kOk)
        ++drifts_accepted_;
      else
        drop(std::string("drift_") + correction::to_string(v),
             "drift estimate (term " + std::to_string(m.leader_term()) + ", seq " + std::to_string(m.seq()) + ")");
      return;
    }
    // The leader lists only drones whose estimate is news (DriftSendPolicy):
    // a message without this drone is normal, not a drop. Every drone of the
    // filter is listed at least every drift_refresh_s.
    ++drifts_for_others_;
  }

  void on_vio(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const Eigen::Vector3d p_vio(p.x(), p.y(), p.z());
    if (!p_vio.allFinite()) return drop("nan_odometry", "VIO position with NaN/Inf");
    const double t = from_msg_time(m.header().stamp());
    // One sample stamped far ahead would hold the rate limit below shut for
    // ever (every real sample "too soon" after it): the hostile peer test
    // found corrected odometry stopping after one such sample.
    if (!(t <= now() + kMaxFutureS))
      return drop("future_odometry", "VIO stamped " + std::to_string(t - now()) + " s ahead of this container's clock");
    if (tf_) publish_tf(m, p_vio, t);
    if (params_.max_rate_hz > 0.0 && have_last_ && t - last_out_t_ < 1.0 / params_.max_rate_hz - 1e-9) return;
    if (!corrector_.has_drift()) drop("no_drift_yet", "passing VIO through until the first drift estimate");
    nav_msgs::msg::Odometry out = m;
    out.header().frame_id(correction::kSwarmFrame);
    out.child_frame_id(drone_ns(drone_id()) + "/base_link");
    const Eigen::Vector3d pc = corrector_.correct(p_vio);
    out.pose().pose().position().x(pc.x());
    out.pose().pose().position().y(pc.y());
    out.pose().pose().position().z(pc.z());
    Eigen::Matrix3d vio_cov;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) vio_cov(r, c) = m.pose().covariance()[r * 6 + c];
    if (!vio_cov.allFinite()) vio_cov.setZero();
    const Eigen::Matrix3d cov = corrector_.corrected_covariance(vio_cov);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.pose().covariance()[r * 6 + c] = cov(r, c);
    out_->publish(out);
    have_last_ = true;
    last_out_t_ = t;
  }

  /// Every VIO sample goes through the drift schedule (it must see each stamp the
  /// corrected odometry may carry); odom -> base_link only through the rate gate.
  void publish_tf(const nav_msgs::msg::Odometry& m, const Eigen::Vector3d& p_vio, double t) {
    tf2_msgs::msg::TFMessage msg;
    // Stamps are copied from the VIO messages, never rebuilt from doubles (a
    // system-time stamp as a double has ~0.2 µs resolution): a tf lookup at the
    // corrected odometry's stamp must hit these exactly.
    const Eigen::Vector3d d = corrector_.has_drift() ? corrector_.current()->drift : Eigen::Vector3d::Zero();
    for (const auto& e : drift_schedule_.on_sample(t, d)) {
      auto x = to_msg(correction::swarm_to_odom(drone_id(), e.drift, e.stamp));
      x.header().stamp(e.stamp == t ? m.header().stamp() : prev_stamp_);
      msg.transforms().push_back(std::move(x));
    }
    prev_stamp_ = m.header().stamp();
    if (tf_gate_.pass(t)) {
      const auto& q = m.pose().pose().orientation();
      const Eigen::Quaterniond q_WB(q.w(), q.x(), q.y(), q.z());
      if (!q_WB.coeffs().allFinite() || q_WB.norm() < 1e-6) {
        drop("bad_orientation_tf", "VIO orientation not a rotation: no odom -> base_link transform");
      } else {
        auto x = to_msg(correction::odom_to_base(drone_id(), p_vio, q_WB, t));
        x.header().stamp(m.header().stamp());
        msg.transforms().push_back(std::move(x));
      }
    }
    if (!msg.transforms().empty()) tf_->publish(msg);
  }

  LocalizationCorrectorParams params_;
  correction::RateGate tf_gate_{params_.tf_max_rate_hz};
  correction::DriftTfSchedule drift_schedule_{params_.tf_drift_period_s};
  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> tf_;
  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> tf_static_;
  common::LatencyTrace latency_trace_;        ///< params_.latency_trace (measurement; usually off)
  builtin_interfaces::msg::Time prev_stamp_;  ///< the previous VIO sample's stamp
  correction::Corrector corrector_;
  std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> out_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> vio_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DriftEstimate>> drift_;
  uint64_t drifts_accepted_ = 0;
  uint64_t drifts_for_others_ = 0;  ///< drift messages that do not list this drone (no news for it)
  bool have_last_ = false;
  double last_out_t_ = 0.0;
  std::shared_ptr<election::ElectedLeader> elected_;  ///< nullptr until found (or none in this container)
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::LocalizationCorrector, "localization_corrector")
