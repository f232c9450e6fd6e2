// drift_estimator: the leader's swarm drift filter (paper section IV) on DDS.
//
// clang-format off
//   @component drift_estimator  [leader-only]
//   in:  /swarm/states           swarmsight_msgs/DroneState      [state]     pose history, propagation
//   in:  /swarm/detections       swarmsight_msgs/DetectionArray  [event]     updates (named / anonymous); reader only while active unless standby_detections
//   in:  /swarm/filter_snapshot  swarmsight_msgs/FilterSnapshot  [snapshot]  other leaders' (failover)
//   out: /swarm/drift            swarmsight_msgs/DriftEstimate   [reliable_state]  news: updates, drift_rate_hz
//   out: /swarm/filter_snapshot  swarmsight_msgs/FilterSnapshot  [snapshot]  at snapshot_rate_hz, ≤ snapshot_max_bytes_per_s
//   out: /swarm/associations     swarmsight_msgs/DetectionArray  [event]     publish_associations only: per fused anonymous frame
//   shares: drift_estimator.filter  estimation::SharedDriftFilter  (blackboard; read by yaw_planner)
//   uses: leader_election.leader  election::ElectedLeader  (blackboard; which of two leaders of one term a snapshot is kept from, if present)
//   @endcomponent
// clang-format on
//
// Every state, active or not, goes into the per-drone VIO pose history and
// SharedDriftFilter::latest, so a drone that becomes leader can fuse late
// detections at once. Only while active (leader) are drones added to the
// filter (at their first state), states propagated (rate-independent Q),
// detections fused and estimates published. Since detections are not kept
// for a later leader, only the leader has a /swarm/detections reader (made
// in on_activate, deleted in on_deactivate): the writers then send each frame
// to one drone, not to every standby (standby_detections: true keeps a
// reader everywhere, for a failover that fuses the next frame without
// waiting for endpoint matching).
//
// Detections carry the IMAGE time: both drones' VIO poses are interpolated at
// that time from the history. A frame newer than some drone's newest state
// waits up to `detection_wait_s` for the states that bracket it (states and
// detections travel separately over the radio). Every rejection is counted by
// reason with drop(): gate, invalid, unknown_drone, same_drone, too_old,
// too_new, unassociated.
//
// Drift messages list only the drones whose estimate is news
// (DriftSendPolicy: moved beyond drift_tolerance_m, σ changed beyond
// drift_sigma_tolerance, or not listed for drift_refresh_s); a timer tick with
// no news publishes nothing. A new term lists every drone again.
//
// Associations (publish_associations, evaluation only): after each fused
// frame with an applied anonymous detection, one DetectionArray with the
// frame's stamp (image time), observer_id and seq and one entry per detection
// of the frame, in the frame's order: target_id = the drone the detection was
// associated with and applied to, -1 for one not applied (unassociated,
// gated, invalid, named). Positions and covariances are not repeated (zero):
// a reader matches entries to the /swarm/detections frame by (seq, index).
// world_sim scores them against the truth it drew the frame from.
//
// Failover: the newest foreign snapshot (common/leader_order.hpp: by term,
// then seq within one leader, and between two leaders of one term the one
// this container's election follows) is kept while
// inactive and imported on activation; the next state of each drone then
// propagates from its last odometry in the snapshot. A snapshot that arrives
// after activation but before any update was applied is imported too (a new
// leader's transient-local delivery can lag its activation); later ones are
// counted and ignored (there is only one leader).
//
// The state intake, readiness, pending frames and fusion are
// estimation::LeaderFusion (leader_fusion.hpp), the same code the bag replay
// runs; this file is the DDS glue around it.
//
// Locking: every access to the shared filter and `latest` holds its mutex (the
// yaw_planner runs on another executor): each LeaderFusion call that is given
// the filter runs under it, one state or one frame per lock, and its drops are
// logged and the drift published after the lock is released. The pose history
// and the pending frames (inside LeaderFusion) are this component's alone (its
// callbacks run one at a time).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "swarmsight/common/latency_trace.hpp"
#include "swarmsight/common/leader_order.hpp"
#include "swarmsight/common/term_bound.hpp"
#include "swarmsight/election/elected_leader.hpp"
#include "swarmsight/estimation/drift_estimator_params.hpp"
#include "swarmsight/estimation/drift_send_policy.hpp"
#include "swarmsight/estimation/fusion_msg.hpp"
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/estimation/shared_filter.hpp"
#include "swarmsight/estimation/snapshot_msg.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
using estimation::DroneId;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using swarmsight_msgs::msg::FilterSnapshot;

namespace {

/// (term, leader, seq): the order of snapshots across leaders (leader_order.hpp).
using SnapshotKey = LeaderStamp;

SnapshotKey key_of(const FilterSnapshot& m) { return {m.leader_term(), m.leader_id(), m.seq()}; }

/// `m` is newer than `than`, with `followed` deciding between two leaders of one term.
bool newer(const SnapshotKey& m, const SnapshotKey& than, std::optional<uint32_t> followed) {
  return order_leader_message(m, than, followed) == LeaderOrder::kNewer;
}

}  // namespace

class DriftEstimator : public Component {
 public:
  explicit DriftEstimator(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<DriftEstimatorParams>();
    fusion_ = estimation::LeaderFusion(estimation::leader_fusion_params(params_));
    send_policy_ = estimation::DriftSendPolicy(params_.send);
    snapshot_pacer_ = estimation::SnapshotPacer(params_.snapshot_rate_hz, params_.snapshot_max_bytes_per_s);
    shared_ = std::make_shared<estimation::SharedDriftFilter>();
    shared_->filter = estimation::DriftFilter(params_.filter);
    share(estimation::kSharedDriftFilter, shared_, "estimation::SharedDriftFilter");
    uses_shared(election::kElectedLeader, "election::ElectedLeader");
    latency_trace_ = common::LatencyTrace(params_.latency_trace, drone_id(), "latency_trace",
                                          "leader_id,term,seq,detection_source_time_s,drift_sent_time_s,"
                                          "detection_received_time_s,detection_taken_time_s");

    drift_out_ = create_publisher<DriftEstimate>(topics::kDrift, QosPreset::kReliableState);
    snapshot_out_ = create_publisher<FilterSnapshot>(topics::kFilterSnapshot, QosPreset::kSnapshot);
    if (params_.publish_associations)
      associations_out_ = create_publisher<DetectionArray>(topics::kAssociations, QosPreset::kEvent);
    states_ = create_subscription<DroneState>(
        topics::kStates, QosPreset::kState, [this](const DroneState& m, const MessageInfo& info) {
          if (!sent_by_drone(info, m.drone_id()))
            return drop("state_sender_mismatch",
                        "state of drone " + std::to_string(m.drone_id()) + " from participant " + info.sender_text());
          on_state(m);
        });
    // Only the leader fuses detections, so by default only its reader exists:
    // created in on_activate, deleted in on_deactivate (standby_detections).
    detections_ = create_subscription_on_demand<DetectionArray>(
        topics::kDetections, QosPreset::kEvent, params_.standby_detections,
        params_.standby_detections ? "" : "reader only while active",
        [this](const DetectionArray& m, const MessageInfo& info) {
          // A frame speaks for its observer: from that drone's participant, or
          // the simulator's (geometric detections of every drone). Without it
          // a peer could fuse detections in an honest observer's name: in the
          // hostile-peer test forged "0 sees 1 at 1 m" frames were gated
          // until the pair's covariance grew, then one passed and moved the
          // drifts by metres (docs/reliability.md, "Hostile peer").
          if (!sent_by_drone_or(info, m.observer_id(), "sim"))
            return drop("detection_sender_mismatch", "detections of drone " + std::to_string(m.observer_id()) +
                                                         " from participant " + info.sender_text());
          if (latency_trace_.on()) last_frame_times_ = {info.source_time, info.reception_time, info.taken_time};
          on_detections(m, info.source_time);
        });
    snapshots_ = create_subscription<FilterSnapshot>(
        topics::kFilterSnapshot, QosPreset::kSnapshot,
        [this](const FilterSnapshot& m, const MessageInfo& info) { on_snapshot(m, info); });
    create_timer(1.0 / params_.drift_rate_hz, [this] {
      if (!active()) return;
      process_pending();
      publish_drift();
    });
    create_timer(1.0 / params_.snapshot_rate_hz, [this] {
      if (active() && snapshot_pacer_.due(now())) publish_snapshot();
    });
  }

  bool leader_only() const override { return true; }

  void on_activate() override {
    if (!params_.standby_detections) enable_subscription(*detections_, true);
    updates_since_activation_ = 0;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      shared_->leader_term = leader_term();
    }
    // The best one was the newest when it came; it is imported unless it is
    // the one imported already (or older than it).
    if (best_snapshot_ && (!imported_ || newer(best_key(), *imported_, best_key().leader_id)) &&
        best_key().term >= own_term_)
      import_best("on activation");
    own_term_ = leader_term();
    send_policy_.reset();  // a new term: every corrector gets every drone at once
    snapshot_pacer_ = estimation::SnapshotPacer(params_.snapshot_rate_hz, params_.snapshot_max_bytes_per_s);
    publish_drift();
  }

  void on_deactivate() override {
    // Frames waiting for states are the next leader's business now.
    fusion_.clear_pending();
    if (!params_.standby_detections) enable_subscription(*detections_, false);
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
    if (imported_)
      s << " (last: leader " << imported_->leader_id << " term " << imported_->term << " seq " << imported_->seq << ")";
    return s.str();
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    uint64_t applied = 0, drones = 0;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      applied = shared_->filter.counters().updates_applied;
      drones = shared_->filter.size();
    }
    std::vector<std::pair<std::string, uint64_t>> c{{"updates_applied", applied},
                                                    {"filter_drones", drones},
                                                    {"drift_published", drift_out_->published()},
                                                    {"snapshots_published", snapshot_out_->published()},
                                                    {"snapshots_imported", snapshots_imported_},
                                                    {"pending_frames", fusion_.pending_frames()},
                                                    // 1 while it has a /swarm/detections reader: the
                                                    // leader, or every drone with standby_detections.
                                                    {"detections_reader", subscription_enabled(*detections_)}};
    if (latency_trace_.on()) c.emplace_back("latency_trace_dropped", latency_trace_.lines_dropped());
    return c;
  }

 private:
  // ---- states ----------------------------------------------------------
  void on_state(const DroneState& m) {
    const estimation::FusionState s = fusion_state(m);
    if (s.t > now() + params_.max_state_future_s)
      return drop("future_state", "state of drone " + std::to_string(s.id) + " stamped " + std::to_string(s.t - now()) +
                                      " s ahead of this container's clock");
    // Only states the fusion took in count as known ids (garbage with new ids fills nothing).
    if (!known_ids_.count(s.id) && known_ids_.size() >= static_cast<size_t>(params_.max_drones))
      return drop("too_many_drones", "state of a new drone id " + std::to_string(s.id) + ": " +
                                         std::to_string(known_ids_.size()) + " ids known already");
    estimation::FusionReport r;
    bool in_history = false;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      in_history = fusion_.on_state(s, active() ? &shared_->filter : nullptr, r);
      if (in_history) known_ids_.insert(s.id);
      if (in_history) {
        auto& latest = shared_->latest[s.id];
        if (s.t >= latest.t) latest = {s.t, s.p_WB, s.v_WB, s.yaw, s.flight_yaw};
      }
    }
    report(r);
    if (in_history && active()) process_pending();
  }

  // ---- detections --------------------------------------------------------
  void on_detections(const DetectionArray& m, double source_time) {
    if (!active()) return;  // the leader fuses; nothing to keep (detections are not replayed)
    estimation::FusionFrame frame = fusion_frame(m);
    frame.source_time = source_time;
    const double t_now = now();
    // Not queued: a frame that can never become ready would only push honest
    // frames out of the bounded queue (max_pending_frames) before their states.
    if (frame.t > t_now + params_.max_state_future_s)
      return drop("future_detection", "detections of drone " + std::to_string(m.observer_id()) + " stamped " +
                                          std::to_string(frame.t - t_now) + " s ahead of this container's clock");
    if (!known_ids_.count(m.observer_id()))
      return drop("unknown_observer",
                  "detections of drone " + std::to_string(m.observer_id()) + ", which sent no state");
    estimation::FusionReport r;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      fusion_.on_detections(std::move(frame), t_now, shared_->filter, r);
    }
    report(r);
  }

  /// One frame per lock and per report, so a drift estimate follows every
  /// frame that applied an update.
  void process_pending() {
    const double t_now = now();
    for (;;) {
      estimation::FusionReport r;
      bool fused = false;
      {
        std::lock_guard<std::mutex> lock(shared_->mu);
        fused = fusion_.process_next_pending(t_now, shared_->filter, r);
      }
      report(r);
      if (!fused) return;
    }
  }

  /// Outside the filter's lock: counts and logs the drops, publishes after updates.
  void report(const estimation::FusionReport& r) {
    for (const auto& [id, n] : r.joined) log()->info("drone {} joined the filter ({} drone(s))", id, n);
    for (const auto& d : r.drops) drop(d.reason, d.detail);
    if (associations_out_) publish_associations(r.associations);
    if (r.updates_applied > 0) {
      updates_since_activation_ += r.updates_applied;
      publish_drift(r.newest_fused_source_time);
    }
  }

  /// One message per frame with an applied association (a frame's
  /// associations are consecutive: a frame is fused in one call).
  void publish_associations(const std::vector<estimation::FusionAssociation>& all) {
    for (std::size_t k = 0; k < all.size();) {
      std::size_t end = k;
      bool any_applied = false;
      for (; end < all.size() && all[end].observer == all[k].observer && all[end].seq == all[k].seq; ++end)
        if (all[end].applied) any_applied = true;
      if (any_applied) {
        DetectionArray m;
        m.header().stamp(to_msg_time(all[k].t));
        m.header().frame_id(drone_ns(all[k].observer) + "/base_link");
        m.observer_id(all[k].observer);
        m.seq(all[k].seq);
        m.detections().resize(all[k].frame_size);
        for (auto& d : m.detections()) d.target_id(-1);
        for (std::size_t a = k; a < end; ++a)
          if (all[a].applied && all[a].index < m.detections().size())
            m.detections()[all[a].index].target_id(static_cast<int32_t>(all[a].target));
        associations_out_->publish(m);
      }
      k = end;
    }
  }

  // ---- snapshots ---------------------------------------------------------
  void on_snapshot(const FilterSnapshot& m, const MessageInfo& info) {
    if (info.from_self) return;
    if (!sent_by_drone(info, m.leader_id()))
      return drop("snapshot_sender_mismatch",
                  "snapshot of leader " + std::to_string(m.leader_id()) + " from participant " + info.sender_text());
    const SnapshotKey key = key_of(m);
    if (best_snapshot_ && !newer(key, best_key(), followed_leader())) return;  // an older leader's, or a repeat
    // Checked on arrival, not only at import: a snapshot that cannot be
    // imported (wrong dimension, NaN) or whose term elections cannot have
    // reached (forged, docs/security.md) must not displace the honest one
    // this drone would import at failover.
    {
      std::string error;
      const auto s = from_msg(m, error);
      common::Status st = common::Status::error("invalid_snapshot", error);
      if (s) {
        estimation::DriftFilter trial(params_.filter);
        st = trial.import_snapshot(*s);
      }
      if (!st.ok())
        return drop(
            st.with_context("leader " + std::to_string(m.leader_id()) + " term " + std::to_string(m.leader_term())));
    }
    if (!snapshot_terms_.admit(m.leader_term(), now()))
      return drop("snapshot_term_jump", "snapshot of leader " + std::to_string(m.leader_id()) + " with term " +
                                            std::to_string(m.leader_term()) + " beyond the bound " +
                                            std::to_string(snapshot_terms_.limit(now())));
    best_snapshot_ = m;
    if (!active()) return;
    // Active already: take it only if nothing of ours would be lost (no update
    // since activation); the next states propagate from its last odometries.
    if (updates_since_activation_ == 0 && (!imported_ || newer(key, *imported_, key.leader_id))) {
      import_best("after activation, before any update");
      publish_drift();
    } else {
      drop("snapshot_while_leader", "snapshot of leader " + std::to_string(m.leader_id()) + " term " +
                                        std::to_string(m.leader_term()) + " ignored: this drone is the leader");
    }
  }

  SnapshotKey best_key() const { return key_of(*best_snapshot_); }

  /// The leader this container's election follows (nullopt: none, or no
  /// leader_election in this container).
  std::optional<uint32_t> followed_leader() {
    if (!elected_) elected_ = blackboard().get<election::ElectedLeader>(election::kElectedLeader);
    if (!elected_) return std::nullopt;
    return elected_->get().id;
  }

  void import_best(const char* when) {
    const FilterSnapshot& m = *best_snapshot_;
    std::string error;
    auto s = from_msg(m, error);
    common::Status st = common::Status::error("invalid_snapshot", "filter snapshot refused: " + error);
    if (s) {
      std::lock_guard<std::mutex> lock(shared_->mu);
      st = shared_->filter.import_snapshot(*s);
    }
    if (!st.ok()) {
      drop(st.with_context("leader " + std::to_string(m.leader_id()) + " term " + std::to_string(m.leader_term())));
      best_snapshot_.reset();
      return;
    }
    imported_ = key_of(m);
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
    snapshot_pacer_.sent(now(), payload_bytes(m));  // what paces the next one
  }

  // ---- drift -------------------------------------------------------------
  /// `detection_source_time` [s]: the DDS source time of the newest frame
  /// fused by the caller (0 = none); only traced. A frame whose update the
  /// send policy holds back is carried by the next estimate that is sent
  /// (news or the refresh), and that one traces it.
  void publish_drift(double detection_source_time = 0.0) {
    untraced_source_time_ = std::max(untraced_source_time_, detection_source_time);
    DriftEstimate m;
    const double t = now();
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      const auto& f = shared_->filter;
      if (f.size() == 0) return;
      std::vector<estimation::DriftSendPolicy::Entry> all;
      all.reserve(f.size());
      for (DroneId id : f.drone_ids()) all.push_back({id, *f.drift(id), *f.drift_covariance(id)});
      const auto listed = send_policy_.select(all, t);
      if (listed.empty()) return;  // no news
      m.drifts().reserve(listed.size());
      for (const std::size_t k : listed) {
        swarmsight_msgs::msg::DroneDrift d;
        d.drone_id(all[k].id);
        d.drift().x(all[k].x.x());
        d.drift().y(all[k].x.y());
        d.drift().z(all[k].x.z());
        for (int r = 0; r < 9; ++r) d.covariance()[r] = all[k].P(r / 3, r % 3);
        m.drifts().push_back(d);
      }
    }
    m.header().stamp(to_msg_time(t));
    m.header().frame_id("swarm");
    m.leader_id(drone_id());
    m.leader_term(leader_term());
    m.seq(++drift_seq_);
    drift_out_->publish(m);
    if (latency_trace_.on() && untraced_source_time_ > 0.0) {
      // The frame's reception (Fast DDS) and hand-off (executor) times when
      // the traced frame is the last one received (else unknown: -1).
      const bool same = last_frame_times_[0] == untraced_source_time_;
      char line[240];
      std::snprintf(line, sizeof(line), "%u,%llu,%llu,%.6f,%.6f,%.6f,%.6f", drone_id(),
                    static_cast<unsigned long long>(m.leader_term()), static_cast<unsigned long long>(m.seq()),
                    untraced_source_time_, common::LatencyTrace::wall_now(), same ? last_frame_times_[1] : -1.0,
                    same ? last_frame_times_[2] : -1.0);
      if (const auto msg = latency_trace_.first_drop_message(latency_trace_.line(line))) log()->warn("{}", *msg);
    }
    untraced_source_time_ = 0.0;
  }

  DriftEstimatorParams params_;
  estimation::LeaderFusion fusion_;
  estimation::DriftSendPolicy send_policy_{estimation::DriftSendParams{}};
  std::shared_ptr<estimation::SharedDriftFilter> shared_;
  std::shared_ptr<Publisher<DriftEstimate>> drift_out_;
  std::shared_ptr<Publisher<FilterSnapshot>> snapshot_out_;
  std::shared_ptr<Publisher<DetectionArray>> associations_out_;  ///< publish_associations only
  std::shared_ptr<Subscription<DroneState>> states_;
  std::shared_ptr<Subscription<DetectionArray>> detections_;
  std::shared_ptr<Subscription<FilterSnapshot>> snapshots_;
  std::optional<FilterSnapshot> best_snapshot_;  ///< newest foreign snapshot heard
  std::optional<SnapshotKey> imported_;          ///< the last one imported
  std::shared_ptr<election::ElectedLeader> elected_;  ///< nullptr until found (or none in this container)
  uint64_t own_term_ = 0;                        ///< term under which this filter last ran
  TermBound snapshot_terms_;                     ///< how far a snapshot's term may be ahead
  std::set<DroneId> known_ids_;                  ///< ids of states taken in (at most max_drones)
  uint64_t updates_since_activation_ = 0;
  uint64_t snapshots_imported_ = 0;
  uint64_t drift_seq_ = 0;
  uint64_t snapshot_seq_ = 0;
  /// snapshot_max_bytes_per_s: the period grows with the snapshot's size.
  estimation::SnapshotPacer snapshot_pacer_{1.0, 0.0};
  common::LatencyTrace latency_trace_;  ///< params_.latency_trace (measurement; usually off)
  /// [s] DDS source time of the newest fused frame no sent estimate has carried yet (0: none).
  double untraced_source_time_ = 0.0;
  /// latency_trace: source, Fast DDS reception and executor take times [s] of the last frame received.
  std::array<double, 3> last_frame_times_{0.0, 0.0, 0.0};
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::DriftEstimator, "drift_estimator")
