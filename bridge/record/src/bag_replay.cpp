#include "swarmsight/bag/bag_replay.hpp"

#include <cmath>
#include <cstring>

#include <yaml-cpp/yaml.h>

#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/estimation/drift_estimator_params.hpp"  // the live component's parameter list
#include "swarmsight/estimation/fusion_msg.hpp"              // the component's message conversion
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/runtime/clock.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/topics.hpp"

namespace swarmsight::bag {

using estimation::DroneId;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;

namespace {

/// The leader's filter, driven by bag messages instead of DDS callbacks: the
/// component's own LeaderFusion, with bag time for the pending frames' wait.
class Replayer {
 public:
  explicit Replayer(const BagReplayParams& p) : filter_(p.filter), fusion_(estimation::leader_fusion_params(p)) {}

  void state(const DroneState& m, double now) {
    ++out_.states;
    estimation::FusionReport r;
    if (fusion_.on_state(components::fusion_state(m), &filter_, r)) fusion_.process_pending(now, filter_, r);
    count(r);
  }

  void detections(const DetectionArray& m, double now) {
    ++out_.detection_frames;
    estimation::FusionReport r;
    fusion_.on_detections(components::fusion_frame(m), now, filter_, r);
    count(r);
  }

  /// The time passes (any bag message): frames that waited long enough go.
  void tick(double now) {
    estimation::FusionReport r;
    fusion_.process_pending(now, filter_, r);
    count(r);
  }

  void compare(const DriftEstimate& m) {
    auto& c = comparison_.emplace();
    ++recorded_;
    double worst = 0.0;
    c.final_recorded.clear();
    for (const auto& d : m.drifts()) {
      const Eigen::Vector3d rec(d.drift().x(), d.drift().y(), d.drift().z());
      c.final_recorded[d.drone_id()] = rec;
      const auto x = filter_.drift(d.drone_id());
      // A drone the replay does not know: the recorded estimate is not reproducible.
      const double diff = x ? (*x - rec).cwiseAbs().maxCoeff() : rec.cwiseAbs().maxCoeff();
      worst = std::max(worst, diff);
    }
    max_diff_ = std::max(max_diff_, worst);
    c.final_max_abs_diff = worst;
  }

  BagReplayResult finish() {
    // The end of the bag: whatever still waits is tried (as the live leader
    // would after detection_wait_s).
    estimation::FusionReport r;
    fusion_.flush_pending(filter_, r);
    count(r);
    out_.drones.assign(filter_.drone_ids().begin(), filter_.drone_ids().end());
    for (DroneId id : filter_.drone_ids()) {
      out_.drift[id] = *filter_.drift(id);
      out_.drift_covariance[id] = *filter_.drift_covariance(id);
    }
    out_.updates_applied = filter_.counters().updates_applied;
    if (comparison_) {
      comparison_->recorded_estimates = recorded_;
      comparison_->max_abs_diff = max_diff_;
      out_.comparison = comparison_;
    }
    return out_;
  }

 private:
  void count(const estimation::FusionReport& r) {
    for (const auto& d : r.drops) ++out_.drops[d.reason];
  }

  estimation::DriftFilter filter_;
  estimation::LeaderFusion fusion_;
  BagReplayResult out_;
  std::optional<DriftComparison> comparison_;
  uint64_t recorded_ = 0;
  double max_diff_ = 0.0;
};

}  // namespace

nlohmann::json BagReplayResult::to_json() const {
  nlohmann::json j;
  j["drones"] = drones;
  nlohmann::json drift_rows = nlohmann::json::array();
  for (uint32_t id : drones) {
    const auto& x = drift.at(id);
    const auto& P = drift_covariance.at(id);
    drift_rows.push_back({{"drone", id},
                          {"drift", {x.x(), x.y(), x.z()}},
                          {"sigma", {std::sqrt(P(0, 0)), std::sqrt(P(1, 1)), std::sqrt(P(2, 2))}}});
  }
  j["drift"] = drift_rows;
  j["states"] = states;
  j["detection_frames"] = detection_frames;
  j["updates_applied"] = updates_applied;
  j["drops"] = drops;
  j["undecodable"] = undecodable;
  if (comparison) {
    j["recorded_drift"] = {{"estimates", comparison->recorded_estimates},
                           {"final_max_abs_diff_m", comparison->final_max_abs_diff},
                           {"max_abs_diff_m", comparison->max_abs_diff}};
  }
  return j;
}

BagReplayResult replay_bag(const BagReader& bag, const BagReplayParams& params) {
  bool has_states = false;
  for (const auto& t : bag.topics()) {
    if (t.topic.name == runtime::topics::kStates) {
      if (t.topic.type != msgs::Traits<DroneState>::ros_name())
        throw BagError(std::string("bag topic ") + runtime::topics::kStates + " has type " + t.topic.type +
                       ", expected " + msgs::Traits<DroneState>::ros_name());
      has_states = true;
    }
  }
  if (!has_states) throw BagError(std::string("the bag has no ") + runtime::topics::kStates + " to replay");

  Replayer rp(params);
  uint64_t undecodable = 0;
  DroneState state;
  DetectionArray frame;
  DriftEstimate drift;
  bag.for_each({runtime::topics::kStates, runtime::topics::kDetections, runtime::topics::kDrift},
               [&](const BagMessage& m) {
                 const double now = static_cast<double>(m.timestamp_ns) * 1e-9;
                 if (m.topic == runtime::topics::kStates) {
                   if (decode_cdr(m.data, state))
                     rp.state(state, now);
                   else
                     ++undecodable;
                 } else if (m.topic == runtime::topics::kDetections) {
                   if (decode_cdr(m.data, frame))
                     rp.detections(frame, now);
                   else
                     ++undecodable;
                 } else {
                   rp.tick(now);
                   if (decode_cdr(m.data, drift))
                     rp.compare(drift);
                   else
                     ++undecodable;
                 }
                 return true;
               });
  auto out = rp.finish();
  out.undecodable = undecodable;
  return out;
}

BagReplayParams load_replay_params(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw params::ParamError(path + ": cannot read YAML: " + e.what());
  }
  // Copy-constructed, never re-assigned: assigning one yaml-cpp node to
  // another writes through into the first one's document.
  std::string owner = path;
  const YAML::Node node = [&]() -> YAML::Node {
    if (!root || !root.IsMap() || !root["components"]) return root;  // a plain map of parameters
    const YAML::Node comps = root["components"];
    for (size_t i = 0; comps.IsSequence() && i < comps.size(); ++i)
      if (comps[i]["component"] && comps[i]["component"].as<std::string>() == "drift_estimator") {
        owner = path + ": components[" + std::to_string(i) + "] (drift_estimator)";
        return comps[i]["params"];
      }
    throw params::ParamError(path + ": container config without a drift_estimator component");
  }();
  const auto p = params::load<components::DriftEstimatorParams>(node, owner);
  BagReplayParams out;
  out.filter = p.filter;
  out.history = p.history;
  out.vio_reset = p.vio_reset;
  out.detection_wait_s = p.detection_wait_s;
  out.max_pending_frames = p.max_pending_frames;
  return out;
}

}  // namespace swarmsight::bag
