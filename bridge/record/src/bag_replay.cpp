#include "swarmsight/bag/bag_replay.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <deque>

#include "drift_estimator_params.hpp"  // components/drift_estimator: the live component's parameter list
#include "swarmsight/bag/cdr.hpp"
#include "swarmsight/estimation/association.hpp"
#include "swarmsight/estimation/swarm_pose_history.hpp"
#include "swarmsight/runtime/clock.hpp"
#include "swarmsight/runtime/topics.hpp"

namespace swarmsight::bag {

using estimation::DroneId;
using estimation::PoseLookupOutcome;
using estimation::UpdateOutcome;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;

namespace {

// The component's drop reasons (drift_estimator_component.cpp), so a replay's
// counts read like the live /swarm/status counters.
const char* reason(PoseLookupOutcome o) {
  switch (o) {
    case PoseLookupOutcome::kEmpty:
      return "unknown_drone";
    case PoseLookupOutcome::kTooOld:
      return "too_old";
    case PoseLookupOutcome::kTooNew:
      return "too_new";
    case PoseLookupOutcome::kInvalid:
    case PoseLookupOutcome::kOk:
      break;
  }
  return "invalid";
}
const char* reason(UpdateOutcome o) {
  switch (o) {
    case UpdateOutcome::kGated:
      return "gate";
    case UpdateOutcome::kUnknownDrone:
      return "unknown_drone";
    case UpdateOutcome::kSameDrone:
      return "same_drone";
    case UpdateOutcome::kInvalid:
    case UpdateOutcome::kApplied:
      break;
  }
  return "invalid";
}

/// The leader's filter, driven by bag messages instead of DDS callbacks.
class Replayer {
 public:
  explicit Replayer(const BagReplayParams& p) : p_(p), filter_(p.filter), poses_(p.history) {}

  void state(const DroneState& m, double now) {
    now_ = now;
    ++out_.states;
    const DroneId id = m.drone_id();
    const double t = runtime::from_msg_time(m.header().stamp());
    estimation::PoseSample s;
    s.t = t;
    const auto& pp = m.pose().position();
    const auto& pq = m.pose().orientation();
    s.p_WB = Eigen::Vector3d(pp.x(), pp.y(), pp.z());
    s.q_WB = Eigen::Quaterniond(pq.w(), pq.x(), pq.y(), pq.z());
    const Eigen::Vector3d v(m.velocity().x(), m.velocity().y(), m.velocity().z());
    if (!std::isfinite(t) || !s.p_WB.allFinite() || !s.q_WB.coeffs().allFinite() || !v.allFinite() ||
        !std::isfinite(m.yaw()) || !std::isfinite(m.flight_yaw()))
      return drop("invalid_state");
    switch (poses_.insert(id, s)) {
      case estimation::PoseInsertOutcome::kInvalid:
        return drop("invalid_state");
      case estimation::PoseInsertOutcome::kTooOld:
        return drop("stale_state");
      case estimation::PoseInsertOutcome::kInserted:
      case estimation::PoseInsertOutcome::kReplaced:
        break;
    }
    if (!filter_.has_drone(id)) filter_.add_drone(id);
    const auto prop = filter_.propagate(id, t, s.p_WB);
    if (prop == estimation::PropagateOutcome::kNonIncreasingTime)
      drop("state_out_of_order");
    else if (prop == estimation::PropagateOutcome::kInvalid)
      drop("invalid_state");
    process_pending();
  }

  void detections(const DetectionArray& m, double now) {
    now_ = now;
    ++out_.detection_frames;
    if (m.detections().empty()) return;
    if (p_.detection_wait_s > 0.0 && !ready(m)) {
      if (pending_.size() >= static_cast<size_t>(p_.max_pending_frames)) {
        DetectionArray oldest = std::move(pending_.front().first);
        pending_.pop_front();
        process(oldest);
      }
      pending_.emplace_back(m, now);
      return;
    }
    process(m);
  }

  /// The time passes (any bag message): frames that waited long enough go.
  void tick(double now) {
    now_ = now;
    process_pending();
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
    while (!pending_.empty()) {
      DetectionArray m = std::move(pending_.front().first);
      pending_.pop_front();
      process(m);
    }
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

  void drop(const std::string& why) { ++out_.drops[why]; }

 private:
  bool ready(const DetectionArray& m) {
    const double t = runtime::from_msg_time(m.header().stamp());
    if (!std::isfinite(t)) return true;
    auto caught_up = [&](DroneId id) {
      const auto* h = poses_.history(id);
      if (!h) return true;
      const auto newest = h->newest();
      return newest && newest->t + p_.history.future_tolerance >= t;
    };
    if (!caught_up(m.observer_id())) return false;
    bool anonymous = false;
    for (const auto& d : m.detections()) {
      if (d.target_id() >= 0) {
        if (!caught_up(static_cast<DroneId>(d.target_id()))) return false;
      } else {
        anonymous = true;
      }
    }
    if (anonymous)
      for (DroneId id : filter_.drone_ids())
        if (!caught_up(id)) return false;
    return true;
  }

  void process_pending() {
    while (!pending_.empty()) {
      auto it = pending_.begin();
      for (; it != pending_.end(); ++it)
        if (now_ - it->second >= p_.detection_wait_s || ready(it->first)) break;
      if (it == pending_.end()) return;
      DetectionArray m = std::move(it->first);
      pending_.erase(it);
      process(m);
    }
  }

  void process(const DetectionArray& m) {
    const DroneId observer = m.observer_id();
    const double t = runtime::from_msg_time(m.header().stamp());
    std::vector<estimation::AnonymousDetection> anonymous;
    for (const auto& d : m.detections()) {
      estimation::AnonymousDetection z;
      z.p_OT_O = Eigen::Vector3d(d.position_body().x(), d.position_body().y(), d.position_body().z());
      for (int k = 0; k < 9; ++k) z.N_O(k / 3, k % 3) = d.covariance()[k];
      if (!z.p_OT_O.allFinite() || !z.N_O.allFinite() || !std::isfinite(t) || d.target_id() < -1) {
        drop("invalid");
        continue;
      }
      if (d.target_id() == -1) {
        anonymous.push_back(z);
        continue;
      }
      const DroneId target = static_cast<DroneId>(d.target_id());
      if (target == observer) {
        drop("same_drone");
        continue;
      }
      const auto b = poses_.measurement_at(observer, target, t, z.p_OT_O, z.N_O);
      if (b.outcome != PoseLookupOutcome::kOk) {
        drop(reason(b.outcome));
        continue;
      }
      apply(b.measurement);
    }
    if (!anonymous.empty()) associate_and_apply(observer, t, anonymous);
  }

  void associate_and_apply(DroneId observer, double t, const std::vector<estimation::AnonymousDetection>& dets) {
    const auto o = poses_.pose_at(observer, t);
    if (o.outcome != PoseLookupOutcome::kOk) {
      for (size_t k = 0; k < dets.size(); ++k) drop(reason(o.outcome));
      return;
    }
    const auto candidates = poses_.candidates_at(t, observer);
    const auto a = estimation::associate(filter_, observer, o.pose.p_WB, o.pose.q_WB, candidates, dets);
    for (size_t k = 0; k < dets.size(); ++k) {
      if (!a.target[k]) {
        drop("unassociated");
        continue;
      }
      estimation::RelativeMeasurement rm;
      rm.observer = observer;
      rm.target = *a.target[k];
      rm.p_WO_vio = o.pose.p_WB;
      rm.q_WO_vio = o.pose.q_WB;
      for (const auto& c : candidates)
        if (c.id == rm.target) rm.p_WT_vio = c.p_WT_vio;
      rm.p_OT_O = dets[k].p_OT_O;
      rm.N_O = dets[k].N_O;
      apply(rm);
    }
  }

  void apply(const estimation::RelativeMeasurement& rm) {
    const auto r = filter_.update(rm);
    if (r.outcome != UpdateOutcome::kApplied) drop(reason(r.outcome));
  }

  BagReplayParams p_;
  estimation::DriftFilter filter_;
  estimation::SwarmPoseHistory poses_;
  std::deque<std::pair<DetectionArray, double>> pending_;  // frame, bag time it arrived [s]
  double now_ = 0.0;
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
  out.detection_wait_s = p.detection_wait_s;
  out.max_pending_frames = p.max_pending_frames;
  return out;
}

}  // namespace swarmsight::bag
