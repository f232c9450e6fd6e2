#pragma once
// One flight of one mode as the world_sim component runs it, without DDS:
// the phases (wait for the swarm with a pre-flight clock, fly at `speed`
// times wall time, drain, finish), what is sent when, what comes back, and
// the report. Pure: wall time is an argument of tick(), outputs go to a
// WorldSimOutputs the caller implements (the component with DDS publishers,
// a unit test with a fake), inputs come in as plain values. The component
// (world_sim_component.cpp) only wires ports to it.
//
// The phases, the pre-flight and the start gate: docs/simulation.md, "The
// world_sim component".
//
// Fidelity (the scenario's, or the `fidelity` param): ideal publishes
// geometric detections with the true ids, sigma per axis, at once, and the
// obstacle ray fan; realistic (issue 14, as apps/simulate's closed_loop)
// publishes sim::RealisticDetector's frames ANONYMOUS (target id -1, the
// leader's drift_estimator associates them), with the detector's nominal
// covariance, sent draw_delay() after the image but stamped at the image
// time, and each drone's obstacle cloud from its own camera (depth_scan over
// the camera FoV to realism.map_range) at realism.map_rate_hz.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "swarmsight/common/stamped_history.hpp"
#include "swarmsight/common/status.hpp"
#include "swarmsight/sim/association_score.hpp"
#include "swarmsight/sim/metrics.hpp"
#include "swarmsight/sim/obstacle_rays.hpp"
#include "swarmsight/sim/realistic_detector.hpp"
#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "swarmsight/sim/sim_pacer.hpp"
#include "swarmsight/sim/sim_world.hpp"
#include "swarmsight/sim/start_gate.hpp"
#include "swarmsight/sim/task_ledger.hpp"
#include "swarmsight/sim/world_sim_params.hpp"

namespace swarmsight::sim {

/// Where a run's outputs go. Stamps are clock time [s] (world time + the pre-flight).
class WorldSimOutputs {
 public:
  virtual ~WorldSimOutputs() = default;
  virtual void clock(double t) = 0;
  /// A VIO sample of drone v.drone, stamped `stamp`.
  virtual void vio(const VioSample& v, double stamp) = 0;
  virtual void truth(uint32_t drone, const DroneTruth& tr, double stamp, uint64_t seq, double flight_yaw) = 0;
  /// One frame of geometric detections of `observer`, stamped `stamp` (the IMAGE time; with
  /// realistic fidelity the frame is sent the detector's latency later). Body frame, each with
  /// its covariance N_O; `anonymous`: send target id -1 (the leader associates), else truth_id.
  virtual void detections(uint32_t observer, double stamp, uint64_t seq, const std::vector<SimDetection>& z,
                          bool anonymous) = 0;
  /// Drone i's plan in its VIO frame: each pose shifted by `shift`, stamped plan time + clock_offset.
  virtual void path(std::size_t drone, const std::vector<TrajectorySample>& plan, const Eigen::Vector3d& shift,
                    double stamp, double clock_offset) = 0;
  /// Obstacle points (VIO frame) of drone i's depth fan; only when has_cloud(i).
  virtual void cloud(std::size_t drone, const std::vector<Eigen::Vector3d>& points_vio, double stamp) = 0;
  virtual bool has_cloud(std::size_t drone) const = 0;
  /// "" when every reader of the outputs is there; else what is missing (for the log).
  virtual std::string missing_readers() const = 0;
};

/// Counters the component publishes on /swarm/status.
struct WorldSimCounters {
  uint64_t detections_published = 0, corrections = 0, yaw_commands = 0;
  uint64_t false_positives_published = 0;  ///< realistic: of detections_published, trunks (truth id -1)
};

class WorldSimRun {
 public:
  enum class Phase { kWaiting, kFlying, kDraining, kDone };

  /// Precondition: params validated. `scenario` with the params' overrides applied.
  WorldSimRun(const WorldSimParams& params, Scenario scenario, WorldSimOutputs& out,
              std::shared_ptr<spdlog::logger> log);

  /// Advances by wall time `wall_s` [s] (a steady clock): call it periodically.
  void tick(double wall_s);

  // ---- inputs; each returns ok or the reason it was dropped (the caller counts it)
  /// Corrected odometry of drone i: p_hat at clock time `stamp`, matched to the VIO sample it corrects.
  common::Status on_corrected(int i, double stamp, const Eigen::Vector3d& p_hat);
  /// A yaw command for drone i (task_id 0: back to the flight heading).
  common::Status on_yaw(int i, double yaw, uint64_t task_id);
  void on_task(uint32_t leader_id, uint64_t leader_term, uint64_t task_id);
  common::Status on_task_status(uint32_t leader_id, uint64_t leader_term, uint64_t task_id, uint8_t status,
                                uint8_t reason);
  void on_component_status(const StatusRecord& r);
  /// The leader's association of realistic frame `seq` of `observer`: per
  /// detection of the frame, in its order, the drone it was associated with
  /// and applied to (-1: not applied). Scored against the truth of the frame
  /// as sent (params score_associations); refused: unknown, too old (sent
  /// more than 10 s before) or repeated frame, other observer or size, and
  /// from `sender`, a drone whose drift_estimator is not active by its last
  /// /swarm/status (association_not_from_leader: another drone's would
  /// score, or take, the frame in the leader's place).
  /// Before and after the flight it is ignored (not counted).
  common::Status on_associations(uint32_t sender, uint32_t observer, uint64_t seq,
                                 const std::vector<std::int64_t>& targets);

  Phase phase() const { return phase_; }
  const Scenario& scenario() const { return scenario_; }
  const SimWorld& world() const { return *world_; }
  const WorldSimCounters& counters() const { return counters_; }
  /// The mode's report once finished (or {"error": ...} after a start timeout); null
  /// before. Also written to params.result when that is set.
  const nlohmann::json& result() const { return result_; }
  std::string summary() const;
  /// The component's total of dropped inputs, for the report.
  void set_drop_total(uint64_t n) { dropped_inputs_ = n; }

 private:
  struct SentVio {
    double t = 0.0;  ///< [s] clock stamp it was sent with
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  };
  void wait(double w);
  void fly(double w);
  void preflight(double w);
  void progress();
  void sample_metrics();
  void publish_outputs();
  void publish_vio(const VioSample& v, double stamp);
  void publish_detections();
  void publish_realistic_detections();
  void send_due_frames(double t);
  std::vector<Eigen::Vector3d> cloud_points(std::size_t i) const;
  void finish();
  void write_result(nlohmann::json j);
  ObstacleFan fan() const;

  WorldSimParams params_;
  Scenario scenario_;
  WorldSimOutputs& out_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<SimWorld> world_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  Rng noise_;
  bool realistic_ = false;  ///< scenario fidelity realistic (not ideal)
  RealisticDetector detector_;
  /// Realistic: frames waiting out their latency (world time of sending, in image order).
  struct PendingFrame {
    double send_at = 0.0;  ///< [s] world time
    double t_image = 0.0;  ///< [s] world time of the image
    uint32_t observer = 0;
    uint64_t seq = 0;
    std::vector<SimDetection> z;
  };
  std::vector<PendingFrame> pending_;
  /// Realistic frames sent, by seq: observer and true id per detection (-1: a
  /// trunk). Kept for kSentFrameKeepS of sim time after sending (a frame that
  /// old is past every pose history and cannot be fused), so the map stays
  /// bounded on any flight length; seqs below forgotten_below_ are too old.
  struct SentFrame {
    uint32_t observer = 0;
    std::vector<int> truth;
    bool scored = false;
    double t_sent = 0.0;  ///< [s] sim time
  };
  static constexpr double kSentFrameKeepS = 10.0;
  std::map<uint64_t, SentFrame> sent_frames_;
  uint64_t forgotten_below_ = 0;
  /// Applied anonymous detections of the leader scored against the truth
  /// (score_associations), and the association messages scored.
  AssociationScore association_;
  std::int64_t association_frames_ = 0;
  /// Latest drop.<reason> counters of each drone's active drift_estimator (its fusion drops).
  std::map<uint32_t, std::map<std::string, uint64_t>> fusion_drops_;
  /// Per drone, from leader_election's status: its current term, leader and
  /// how often its decision changed (a swarm that starts cleanly: term 1, one change).
  struct ElectionTally {
    uint64_t term = 0, changes = 0, leader_id = 0;
    bool has_leader = false;
  };
  std::map<uint32_t, ElectionTally> election_;
  /// Stamp of the latest status of each active drift_estimator / yaw_planner
  /// (drone, component): the sources of the report's tallies.
  std::map<std::pair<uint32_t, std::string>, double> tally_stamps_;
  bool tallies_fresh(double stamp_s, std::string& stale) const;
  SimPacer pacer_;
  StartGate gate_;
  TaskLedger ledger_;
  std::vector<common::StampedHistory<SentVio>> sent_vio_;  ///< per drone, the last 2 s
  WorldSimCounters counters_;
  nlohmann::json result_;
  uint64_t dropped_inputs_ = 0;
  Phase phase_ = Phase::kWaiting;
  double t0_ = 0.0;  ///< [s] clock time of world time 0 (the end of the pre-flight)
  double wait_start_ = 0.0, next_wait_report_ = 0.0, flight_wall0_ = 0.0, drain_wall_start_ = 0.0;
  double end_time_ = 0.0, next_truth_ = 0.0, next_frame_ = 0.0, next_path_ = 0.0, next_cloud_ = 0.0;
  double next_progress_ = 0.0;
  std::int64_t next_sample_ = 0, updates_applied_ = 0;
  uint64_t truth_seq_ = 0, det_seq_ = 0;
};

/// The scenario a world_sim runs: the file, with the params' seed / duration / distance overrides.
/// Throws params::ParamError naming `owner` when no scenario is given.
Scenario load_world_scenario(const WorldSimParams& params, const std::string& owner);

}  // namespace swarmsight::sim
