// drift_estimator: the leader's swarm drift filter (paper section IV) on DDS.
//
//   @component drift_estimator  [leader-only]
//   in:  /swarm/states           swarmsight_msgs/DroneState      [state]     pose history, propagation
//   in:  /swarm/detections       swarmsight_msgs/DetectionArray  [event]     updates (named / anonymous)
//   in:  /swarm/filter_snapshot  swarmsight_msgs/FilterSnapshot  [snapshot]  other leaders' (failover)
//   out: /swarm/drift            swarmsight_msgs/DriftEstimate   [reliable_state]  after updates, >= drift_rate_hz
//   out: /swarm/filter_snapshot  swarmsight_msgs/FilterSnapshot  [snapshot]  at snapshot_rate_hz
//   blackboard: "drift_estimator.filter" = estimation::SharedDriftFilter (read by yaw_planner)
//   @endcomponent
//
// Every state, active or not, goes into the per-drone VIO pose history and
// SharedDriftFilter::latest, so a drone that becomes leader can fuse late
// detections at once. Only while active (leader) are drones added to the
// filter (at their first state), states propagated (rate-independent Q),
// detections fused and estimates published.
//
// Detections carry the IMAGE time: both drones' VIO poses are interpolated at
// that time from the history. A frame newer than some drone's newest state
// waits up to `detection_wait_s` for the states that bracket it (states and
// detections travel separately over the radio). Every rejection is counted by
// reason with drop(): gate, invalid, unknown_drone, same_drone, too_old,
// too_new, unassociated.
//
// Failover: the newest foreign snapshot (by term, then seq) is kept while
// inactive and imported on activation; the next state of each drone then
// propagates from its last odometry in the snapshot. A snapshot that arrives
// after activation but before any update was applied is imported too (a new
// leader's transient-local delivery can lag its activation); later ones are
// counted and ignored (there is only one leader).
//
// Locking: every access to the shared filter and `latest` holds its mutex (the
// yaw_planner runs on another executor); the pose history and the pending
// frames are this component's alone (its callbacks run one at a time).
#include <cmath>
#include <deque>
#include <optional>
#include <sstream>
#include <utility>

#include "drift_estimator_params.hpp"
#include "snapshot_msg.hpp"
#include "swarmsight/estimation/association.hpp"
#include "swarmsight/estimation/shared_filter.hpp"
#include "swarmsight/estimation/swarm_pose_history.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
using estimation::DroneId;
using estimation::PoseLookupOutcome;
using estimation::UpdateOutcome;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using swarmsight_msgs::msg::FilterSnapshot;

namespace {

const char* drop_reason(PoseLookupOutcome o) {
  switch (o) {
    case PoseLookupOutcome::kEmpty: return "unknown_drone";
    case PoseLookupOutcome::kTooOld: return "too_old";
    case PoseLookupOutcome::kTooNew: return "too_new";
    case PoseLookupOutcome::kInvalid:
    case PoseLookupOutcome::kOk: break;
  }
  return "invalid";
}

const char* drop_reason(UpdateOutcome o) {
  switch (o) {
    case UpdateOutcome::kGated: return "gate";
    case UpdateOutcome::kUnknownDrone: return "unknown_drone";
    case UpdateOutcome::kSameDrone: return "same_drone";
    case UpdateOutcome::kInvalid:
    case UpdateOutcome::kApplied: break;
  }
  return "invalid";
}

/// (term, seq): the order of snapshots across leaders.
using SnapshotKey = std::pair<uint64_t, uint64_t>;

}  // namespace

class DriftEstimator : public Component {
 public:
  explicit DriftEstimator(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<DriftEstimatorParams>();
    poses_ = estimation::SwarmPoseHistory(params_.history);
    shared_ = std::make_shared<estimation::SharedDriftFilter>();
    shared_->filter = estimation::DriftFilter(params_.filter);
    blackboard().put(estimation::kSharedDriftFilter, shared_);

    drift_out_ = create_publisher<DriftEstimate>(topics::kDrift, QosPreset::kReliableState);
    snapshot_out_ = create_publisher<FilterSnapshot>(topics::kFilterSnapshot, QosPreset::kSnapshot);
    states_ = create_subscription<DroneState>(topics::kStates, QosPreset::kState,
                                              [this](const DroneState& m, const MessageInfo&) { on_state(m); });
    detections_ = create_subscription<DetectionArray>(
        topics::kDetections, QosPreset::kEvent,
        [this](const DetectionArray& m, const MessageInfo&) { on_detections(m); });
    snapshots_ = create_subscription<FilterSnapshot>(
        topics::kFilterSnapshot, QosPreset::kSnapshot,
        [this](const FilterSnapshot& m, const MessageInfo& info) { on_snapshot(m, info); });
    create_timer(1.0 / params_.drift_rate_hz, [this] {
      if (!active()) return;
      process_pending();
      publish_drift();
    });
    create_timer(1.0 / params_.snapshot_rate_hz, [this] {
      if (active()) publish_snapshot();
    });
  }

  bool leader_only() const override { return true; }

  void on_activate() override {
    updates_since_activation_ = 0;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      shared_->leader_term = leader_term();
    }
    if (best_snapshot_ && (!imported_ || best_key() > *imported_) && best_key().first >= own_term_)
      import_best("on activation");
    own_term_ = leader_term();
    publish_drift();
  }

  void on_deactivate() override {
    // Frames waiting for states are the next leader's business now.
    pending_.clear();
  }

  std::string summary() const override {
    std::ostringstream s;
    size_t n = 0;
    uint64_t applied = 0;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      n = shared_->filter.size();
      applied = shared_->filter.counters().updates_applied;
    }
    s << "filter of " << n << " drone(s), " << applied << " update(s) applied, " << drift_out_->published()
      << " drift estimate(s) and " << snapshot_out_->published() << " snapshot(s) published, "
      << snapshots_imported_ << " snapshot(s) imported";
    if (imported_) s << " (last: term " << imported_->first << " seq " << imported_->second << ")";
    return s.str();
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    uint64_t applied = 0, drones = 0;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      applied = shared_->filter.counters().updates_applied;
      drones = shared_->filter.size();
    }
    return {{"updates_applied", applied},
            {"filter_drones", drones},
            {"drift_published", drift_out_->published()},
            {"snapshots_published", snapshot_out_->published()},
            {"snapshots_imported", snapshots_imported_},
            {"pending_frames", pending_.size()}};
  }

 private:
  struct PendingFrame {
    DetectionArray msg;
    double received = 0.0;  ///< [s] component clock
  };

  // ---- states ----------------------------------------------------------
  void on_state(const DroneState& m) {
    const DroneId id = m.drone_id();
    const double t = from_msg_time(m.header().stamp());
    const auto& pp = m.pose().position();
    const auto& pq = m.pose().orientation();
    estimation::PoseSample s;
    s.t = t;
    s.p_WB = Eigen::Vector3d(pp.x(), pp.y(), pp.z());
    s.q_WB = Eigen::Quaterniond(pq.w(), pq.x(), pq.y(), pq.z());
    const Eigen::Vector3d v(m.velocity().x(), m.velocity().y(), m.velocity().z());
    if (!std::isfinite(t) || !s.p_WB.allFinite() || !s.q_WB.coeffs().allFinite() || !v.allFinite() ||
        !std::isfinite(m.yaw()) || !std::isfinite(m.flight_yaw()))
      return drop("invalid_state", "state of drone " + std::to_string(id) + " with NaN/Inf");
    switch (poses_.insert(id, s)) {
      case estimation::PoseInsertOutcome::kInvalid:
        return drop("invalid_state", "state of drone " + std::to_string(id) + " with a zero quaternion");
      case estimation::PoseInsertOutcome::kTooOld:
        return drop("stale_state", "state of drone " + std::to_string(id) + " older than the pose history");
      case estimation::PoseInsertOutcome::kInserted:
      case estimation::PoseInsertOutcome::kReplaced: break;
    }
    estimation::PropagateOutcome prop = estimation::PropagateOutcome::kApplied;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      auto& latest = shared_->latest[id];
      if (t >= latest.t) latest = {t, s.p_WB, v, m.yaw(), m.flight_yaw()};
      if (active()) {
        if (!shared_->filter.has_drone(id)) {
          shared_->filter.add_drone(id);
          log()->info("drone {} joined the filter ({} drone(s))", id, shared_->filter.size());
        }
        prop = shared_->filter.propagate(id, t, s.p_WB);
      }
    }
    if (!active()) return;
    if (prop == estimation::PropagateOutcome::kNonIncreasingTime)
      drop("state_out_of_order", "state of drone " + std::to_string(id) + " not newer than its last one");
    else if (prop == estimation::PropagateOutcome::kInvalid)
      drop("invalid_state", "state of drone " + std::to_string(id));
    process_pending();
  }

  // ---- detections --------------------------------------------------------
  void on_detections(const DetectionArray& m) {
    if (!active()) return;  // the leader fuses; nothing to keep (detections are not replayed)
    if (m.detections().empty()) return;
    if (params_.detection_wait_s > 0.0 && !ready(m)) {
      if (pending_.size() >= static_cast<size_t>(params_.max_pending_frames)) {
        PendingFrame oldest = std::move(pending_.front());
        pending_.pop_front();
        process(oldest.msg);
      }
      pending_.push_back({m, now()});
      return;
    }
    process(m);
  }

  /// True when every drone the frame needs has a state at or after its image
  /// time (within the history's future tolerance), or can never have one
  /// (no state at all: unknown, counted as such).
  bool ready(const DetectionArray& m) {
    const double t = from_msg_time(m.header().stamp());
    if (!std::isfinite(t)) return true;
    auto has_caught_up = [&](DroneId id) {
      const auto* h = poses_.history(id);
      if (!h) return true;
      const auto newest = h->newest();
      return newest && newest->t + params_.history.future_tolerance >= t;
    };
    if (!has_caught_up(m.observer_id())) return false;
    bool anonymous = false;
    for (const auto& d : m.detections()) {
      if (d.target_id() >= 0) {
        if (!has_caught_up(static_cast<DroneId>(d.target_id()))) return false;
      } else {
        anonymous = true;
      }
    }
    if (anonymous) {
      std::vector<DroneId> ids;
      {
        std::lock_guard<std::mutex> lock(shared_->mu);
        ids = shared_->filter.drone_ids();
      }
      for (DroneId id : ids)
        if (!has_caught_up(id)) return false;
    }
    return true;
  }

  void process_pending() {
    const double t_now = now();
    while (!pending_.empty()) {
      auto it = pending_.begin();
      for (; it != pending_.end(); ++it)
        if (t_now - it->received >= params_.detection_wait_s || ready(it->msg)) break;
      if (it == pending_.end()) return;
      DetectionArray m = std::move(it->msg);
      pending_.erase(it);
      process(m);
    }
  }

  void process(const DetectionArray& m) {
    const DroneId observer = m.observer_id();
    const double t = from_msg_time(m.header().stamp());
    const std::string frame = "frame of drone " + std::to_string(observer) + " seq " + std::to_string(m.seq());
    size_t applied = 0;
    std::vector<estimation::AnonymousDetection> anonymous;
    for (const auto& d : m.detections()) {
      estimation::AnonymousDetection z;
      z.p_OT_O = Eigen::Vector3d(d.position_body().x(), d.position_body().y(), d.position_body().z());
      for (int k = 0; k < 9; ++k) z.N_O(k / 3, k % 3) = d.covariance()[k];
      if (!z.p_OT_O.allFinite() || !z.N_O.allFinite() || !std::isfinite(t) || d.target_id() < -1) {
        drop("invalid", frame + ": NaN/Inf, bad stamp or target id " + std::to_string(d.target_id()));
        continue;
      }
      if (d.target_id() == -1) {
        anonymous.push_back(z);
        continue;
      }
      const DroneId target = static_cast<DroneId>(d.target_id());
      if (target == observer) {
        drop("same_drone", frame + ": target is the observer");
        continue;
      }
      const auto b = poses_.measurement_at(observer, target, t, z.p_OT_O, z.N_O);
      if (b.outcome != PoseLookupOutcome::kOk) {
        drop(drop_reason(b.outcome), frame + ": poses of " + std::to_string(observer) + "/" +
                                         std::to_string(target) + " at the image time: " + to_string(b.outcome));
        continue;
      }
      applied += apply(b.measurement, frame);
    }
    if (!anonymous.empty()) applied += associate_and_apply(observer, t, anonymous, frame);
    if (applied > 0) {
      updates_since_activation_ += applied;
      publish_drift();
    }
  }

  size_t associate_and_apply(DroneId observer, double t, const std::vector<estimation::AnonymousDetection>& dets,
                             const std::string& frame) {
    const auto o = poses_.pose_at(observer, t);
    if (o.outcome != PoseLookupOutcome::kOk) {
      for (size_t k = 0; k < dets.size(); ++k)
        drop(drop_reason(o.outcome), frame + ": observer pose at the image time: " + to_string(o.outcome));
      return 0;
    }
    const auto candidates = poses_.candidates_at(t, observer);
    estimation::AssociationResult a;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      a = estimation::associate(shared_->filter, observer, o.pose.p_WB, o.pose.q_WB, candidates, dets);
    }
    size_t applied = 0;
    for (size_t k = 0; k < dets.size(); ++k) {
      if (!a.target[k]) {
        drop("unassociated", frame + ": anonymous detection matches no drone inside the gate");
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
      applied += apply(rm, frame);
    }
    return applied;
  }

  size_t apply(const estimation::RelativeMeasurement& rm, const std::string& frame) {
    estimation::UpdateResult r;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      r = shared_->filter.update(rm);
    }
    if (r.outcome == UpdateOutcome::kApplied) return 1;
    std::ostringstream why;
    why << frame << ": " << rm.observer << " -> " << rm.target << ": " << to_string(r.outcome);
    if (r.outcome == UpdateOutcome::kGated) why << " (Mahalanobis^2 " << r.mahalanobis_sq << ")";
    drop(drop_reason(r.outcome), why.str());
    return 0;
  }

  // ---- snapshots ---------------------------------------------------------
  void on_snapshot(const FilterSnapshot& m, const MessageInfo& info) {
    if (info.from_self) return;
    const SnapshotKey key{m.leader_term(), m.seq()};
    if (best_snapshot_ && key <= best_key()) return;  // an older leader's, or a repeat
    best_snapshot_ = m;
    if (!active()) return;
    // Active already: take it only if nothing of ours would be lost (no update
    // since activation); the next states propagate from its last odometries.
    if (updates_since_activation_ == 0 && (!imported_ || key > *imported_)) {
      import_best("after activation, before any update");
      publish_drift();
    } else {
      drop("snapshot_while_leader", "snapshot of leader " + std::to_string(m.leader_id()) + " term " +
                                        std::to_string(m.leader_term()) + " ignored: this drone is the leader");
    }
  }

  SnapshotKey best_key() const { return {best_snapshot_->leader_term(), best_snapshot_->seq()}; }

  void import_best(const char* when) {
    const FilterSnapshot& m = *best_snapshot_;
    std::string error;
    auto s = from_msg(m, error);
    estimation::Status st;
    if (s) {
      std::lock_guard<std::mutex> lock(shared_->mu);
      st = shared_->filter.import_snapshot(*s);
    } else {
      st.error = "filter snapshot refused: " + error;
    }
    if (!st.ok()) {
      drop("invalid_snapshot", "leader " + std::to_string(m.leader_id()) + " term " +
                                   std::to_string(m.leader_term()) + ": " + st.error);
      best_snapshot_.reset();
      return;
    }
    imported_ = SnapshotKey{m.leader_term(), m.seq()};
    ++snapshots_imported_;
    log()->info("imported filter snapshot {}: leader {} term {} seq {}: {} drone(s), {} update(s) applied so far",
                when, m.leader_id(), m.leader_term(), m.seq(), s->drone_ids.size(), s->counters.updates_applied);
  }

  void publish_snapshot() {
    FilterSnapshot m;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      if (shared_->filter.size() == 0) return;
      to_msg(shared_->filter.export_snapshot(), m);
    }
    m.header().stamp(to_msg_time(now()));
    m.header().frame_id("swarm");
    m.leader_id(drone_id());
    m.leader_term(leader_term());
    m.seq(++snapshot_seq_);
    snapshot_out_->publish(m);
  }

  // ---- drift -------------------------------------------------------------
  void publish_drift() {
    DriftEstimate m;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      const auto& f = shared_->filter;
      if (f.size() == 0) return;
      m.drifts().reserve(f.size());
      for (DroneId id : f.drone_ids()) {
        swarmsight_msgs::msg::DroneDrift d;
        d.drone_id(id);
        const Eigen::Vector3d x = *f.drift(id);
        const Eigen::Matrix3d P = *f.drift_covariance(id);
        d.drift().x(x.x());
        d.drift().y(x.y());
        d.drift().z(x.z());
        for (int k = 0; k < 9; ++k) d.covariance()[k] = P(k / 3, k % 3);
        m.drifts().push_back(d);
      }
    }
    m.header().stamp(to_msg_time(now()));
    m.header().frame_id("swarm");
    m.leader_id(drone_id());
    m.leader_term(leader_term());
    m.seq(++drift_seq_);
    drift_out_->publish(m);
  }

  DriftEstimatorParams params_;
  estimation::SwarmPoseHistory poses_;
  std::shared_ptr<estimation::SharedDriftFilter> shared_;
  std::shared_ptr<Publisher<DriftEstimate>> drift_out_;
  std::shared_ptr<Publisher<FilterSnapshot>> snapshot_out_;
  std::shared_ptr<Subscription<DroneState>> states_;
  std::shared_ptr<Subscription<DetectionArray>> detections_;
  std::shared_ptr<Subscription<FilterSnapshot>> snapshots_;
  std::deque<PendingFrame> pending_;
  std::optional<FilterSnapshot> best_snapshot_;  ///< newest foreign snapshot heard
  std::optional<SnapshotKey> imported_;          ///< the last one imported
  uint64_t own_term_ = 0;                        ///< term under which this filter last ran
  uint64_t updates_since_activation_ = 0;
  uint64_t snapshots_imported_ = 0;
  uint64_t drift_seq_ = 0;
  uint64_t snapshot_seq_ = 0;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::DriftEstimator, "drift_estimator")
