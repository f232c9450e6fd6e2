// localization_corrector: this drone's corrected odometry (paper section IV).
//
//   @component localization_corrector
//   in:  ~/vio/odometry  nav_msgs/Odometry              [sensor]
//   in:  /swarm/drift    swarmsight_msgs/DriftEstimate  [reliable_state]
//   out: ~/odometry      nav_msgs/Odometry              [viz]   corrected, with covariance
//   @endcomponent
//
// Every VIO odometry is republished (decimated to `max_rate_hz`) with its
// position corrected by the latest drift of this drone, p = p_vio − d̂, and the
// drift covariance added to the pose covariance's xyz block. frame_id is
// "drone_<id>/odom", child_frame_id "drone_<id>/base_link". Before the first
// drift estimate the VIO is passed through (d̂ = 0) and counted.
#include <cmath>

#include "swarmsight/correction/corrector.hpp"
#include "swarmsight/correction/localization_corrector_params.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

using correction::LocalizationCorrectorParams;  // include/swarmsight/correction/localization_corrector_params.hpp

class LocalizationCorrector : public Component {
 public:
  explicit LocalizationCorrector(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<LocalizationCorrectorParams>();
    out_ = create_publisher<nav_msgs::msg::Odometry>(topics::kOdometry, QosPreset::kViz);
    vio_ = create_subscription<nav_msgs::msg::Odometry>(
        topics::kVioOdometry, QosPreset::kSensor,
        [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_vio(m); });
    drift_ = create_subscription<swarmsight_msgs::msg::DriftEstimate>(
        topics::kDrift, QosPreset::kReliableState,
        [this](const swarmsight_msgs::msg::DriftEstimate& m, const MessageInfo&) { on_drift(m); });
  }

  std::string summary() const override {
    return "published " + std::to_string(out_->published()) + " corrected odometries, " +
           std::to_string(drifts_accepted_) + " drift estimates applied" +
           (corrector_.has_drift() ? "" : " (no drift estimate yet: VIO passed through)");
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"published", out_->published()}, {"drifts_accepted", drifts_accepted_}};
  }

 private:
  void on_drift(const swarmsight_msgs::msg::DriftEstimate& m) {
    for (const auto& d : m.drifts()) {
      if (d.drone_id() != drone_id()) continue;
      correction::DriftSample s;
      s.leader_term = m.leader_term();
      s.seq = m.seq();
      s.stamp = from_msg_time(m.header().stamp());
      s.drift = {d.drift().x(), d.drift().y(), d.drift().z()};
      for (int i = 0; i < 9; ++i) s.covariance(i / 3, i % 3) = d.covariance()[i];
      const auto v = corrector_.offer(s);
      if (v == correction::DriftVerdict::kAccepted)
        ++drifts_accepted_;
      else
        drop(std::string("drift_") + correction::to_string(v),
             "drift estimate (term " + std::to_string(m.leader_term()) + ", seq " + std::to_string(m.seq()) + ")");
      return;
    }
    drop("drift_without_this_drone", "drift estimate from leader " + std::to_string(m.leader_id()) +
                                          " does not list drone " + std::to_string(drone_id()));
  }

  void on_vio(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const Eigen::Vector3d p_vio(p.x(), p.y(), p.z());
    if (!p_vio.allFinite()) return drop("nan_odometry", "VIO position with NaN/Inf");
    const double t = from_msg_time(m.header().stamp());
    if (params_.max_rate_hz > 0.0 && have_last_ && t - last_out_t_ < 1.0 / params_.max_rate_hz - 1e-9) return;
    if (!corrector_.has_drift()) drop("no_drift_yet", "passing VIO through until the first drift estimate");
    nav_msgs::msg::Odometry out = m;
    out.header().frame_id(drone_ns(drone_id()) + "/odom");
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

  LocalizationCorrectorParams params_;
  correction::Corrector corrector_;
  std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> out_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> vio_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DriftEstimate>> drift_;
  uint64_t drifts_accepted_ = 0;
  bool have_last_ = false;
  double last_out_t_ = 0.0;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::LocalizationCorrector, "localization_corrector")
