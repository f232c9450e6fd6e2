// world_sim: the world simulator as a DDS component (issue 6), loaded into the
// sim container (`role: sim`, system clock: it IS the clock) by
// `swarmsight launch`. It owns a sim::SimWorld for one flight of one mode and
// advances it at `speed` times wall time (as far as the CPU allows).
//
// One port per line, as ports_docs_test reads it:
// clang-format off
//   @component world_sim
//   out: /clock                       rosgraph_msgs/Clock             [clock]   after every step
//   out: /drone_<i>/vio/odometry      nav_msgs/Odometry               [sensor]  every VIO tick (vio.rate_hz)
//   out: /sim/ground_truth            swarmsight_msgs/DroneState      [state]   TRUE poses, frame "world", ground_truth_rate_hz
//   out: /swarm/detections            swarmsight_msgs/DetectionArray  [event]   geometric, per observer per frame (realistic: anonymous, late)
//   out: /drone_<i>/planned_path      nav_msgs/Path                   [sensor]  active mode, VIO frame, path_rate_hz
//   out: /drone_<i>/obstacles         sensor_msgs/PointCloud2         [sensor]  active mode, geometric, VIO frame (realistic: own camera)
//   in:  /drone_<i>/odometry          nav_msgs/Odometry               [sensor]  corrected; what the controller flies on
//   in:  /drone_<i>/yaw_command       swarmsight_msgs/YawCommand      [command] active mode: yaw set-point / back to heading
//   in:  /swarm/observation_tasks     swarmsight_msgs/ObservationTask [command] counted (tasks sent)
//   in:  /swarm/task_status           swarmsight_msgs/TaskStatus      [event]   counted (accepted, rejected, done, aborted)
//   in:  /swarm/status                swarmsight_msgs/ComponentStatus [status]  drift_estimator's updates_applied, yaw_planner's timeouts
//   in:  /swarm/associations          swarmsight_msgs/DetectionArray  [event]   score_associations: the leader's, scored against the truth
//   @endcomponent
// clang-format on
//
// How it flies, the pre-flight and the start gate, and what the report holds:
// docs/simulation.md, "The world_sim component". The flight itself is the pure
// sim::WorldSimRun (sim/world_sim_run.hpp: phases, pacing, the start gate, the
// task ledger, the report), tested without DDS; this file gives it ports: it
// turns its outputs into messages (sim/world_msgs.hpp) and messages into its inputs.
#include <chrono>
#include <cmath>

#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/sim/world_msgs.hpp"
#include "swarmsight/sim/world_sim_params.hpp"
#include "swarmsight/sim/world_sim_run.hpp"

// With vio_output: px4 the simulator is a PX4 per drone instead (UXRCE_DDS_NS =
// drone_<i>): /drone_<i>/vio/odometry is replaced by /drone_<i>/fmu/out/vehicle_odometry
// (px4_msgs/VehicleOdometry, NED/FRD, [sensor], every VIO tick) and
// /drone_<i>/fmu/out/vehicle_status_v1 (px4_msgs/VehicleStatus, offboard, [sensor],
// 5 Hz); px4_bridge in each drone container turns it back into ~/vio/odometry.
// (docs/simulation.md, "--vio px4").

namespace swarmsight::components {

using namespace swarmsight::runtime;
using sim::WorldSimParams;
namespace TS = swarmsight_msgs::msg::TaskStatus_Constants;
static_assert(sim::task_status::kAccepted == TS::ACCEPTED && sim::task_status::kRejected == TS::REJECTED &&
                  sim::task_status::kDone == TS::DONE && sim::task_status::kAborted == TS::ABORTED &&
                  sim::task_status::kReasonSafety == TS::REASON_SAFETY &&
                  sim::task_status::kReasonVisibility == TS::REASON_VISIBILITY,
              "sim::task_status must mirror swarmsight_msgs/TaskStatus");

class WorldSim : public Component, private sim::WorldSimOutputs {
 public:
  explicit WorldSim(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<WorldSimParams>()),
        run_(params_, sim::load_world_scenario(params_, context().params_owner), *this, log()) {
    const sim::Scenario& sc = run_.scenario();
    const int n = sc.drones();
    const std::string& mode = params_.mode;
    clock_out_ = create_publisher<rosgraph_msgs::msg::Clock>(topics::kClock, QosPreset::kClock);
    truth_out_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kGroundTruth, QosPreset::kState);
    const bool geometric = params_.detections == "geometric";
    if (mode != "vio" && geometric)
      det_out_ = create_publisher<swarmsight_msgs::msg::DetectionArray>(topics::kDetections, QosPreset::kEvent);
    drones_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      Drone& d = drones_[static_cast<std::size_t>(i)];
      const auto id = static_cast<uint32_t>(i);
      d.frame = drone_ns(id) + "/odom";
      if (params_.vio_output == "px4") {
        d.px4_out = create_publisher<px4_msgs::msg::VehicleOdometry>(expand_topic("~/fmu/out/vehicle_odometry", id),
                                                                     QosPreset::kSensor);
        d.px4_status_out = create_publisher<px4_msgs::msg::VehicleStatus>(
            expand_topic("~/fmu/out/vehicle_status_v1", id), QosPreset::kSensor);
      } else {
        d.vio_out =
            create_publisher<nav_msgs::msg::Odometry>(expand_topic(topics::kVioOdometry, id), QosPreset::kSensor);
      }
      if (mode == "active") {
        d.path_out = create_publisher<nav_msgs::msg::Path>(expand_topic(topics::kPlannedPath, id), QosPreset::kSensor);
        // Rendered perception: local_mapper maps from camera_sim's depth images instead.
        if (geometric)
          d.cloud_out =
              create_publisher<sensor_msgs::msg::PointCloud2>(expand_topic(topics::kObstacles, id), QosPreset::kSensor);
        d.yaw_in = create_subscription<swarmsight_msgs::msg::YawCommand>(
            expand_topic(topics::kYawCommand, id), QosPreset::kCommand,
            [this, i](const swarmsight_msgs::msg::YawCommand& m, const MessageInfo& info) {
              if (from_drone(info, i, "yaw command"))
                count(run_.on_yaw(i, m.yaw(), m.task_id()), "yaw command of drone " + std::to_string(i));
            });
      }
      if (mode != "vio")
        d.odom_in = create_subscription<nav_msgs::msg::Odometry>(
            expand_topic(topics::kOdometry, id), QosPreset::kSensor,
            [this, i](const nav_msgs::msg::Odometry& m, const MessageInfo& info) {
              if (from_drone(info, i, "corrected odometry")) on_corrected(i, m);
            });
    }
    if (mode == "active") {
      tasks_in_ = create_subscription<swarmsight_msgs::msg::ObservationTask>(
          topics::kObservationTasks, QosPreset::kCommand,
          [this](const swarmsight_msgs::msg::ObservationTask& m, const MessageInfo& info) {
            if (from_drone(info, static_cast<int>(m.leader_id()), "task"))
              run_.on_task(m.leader_id(), m.leader_term(), m.task_id());
          });
      status_in_ = create_subscription<swarmsight_msgs::msg::TaskStatus>(
          topics::kTaskStatus, QosPreset::kEvent,
          [this](const swarmsight_msgs::msg::TaskStatus& m, const MessageInfo& info) {
            if (run_.phase() == sim::WorldSimRun::Phase::kWaiting ||
                !from_drone(info, static_cast<int>(m.observer_id()), "task status"))
              return;
            count(run_.on_task_status(m.leader_id(), m.leader_term(), m.task_id(), m.status(), m.reason()),
                  "task status " + std::to_string(m.status()));
          });
    }
    if (mode != "vio")
      comp_status_in_ = create_subscription<swarmsight_msgs::msg::ComponentStatus>(
          topics::kStatus, QosPreset::kStatus,
          [this](const swarmsight_msgs::msg::ComponentStatus& m, const MessageInfo&) {
            sim::StatusRecord r{m.drone_id(), m.component_name(), m.active(), {}, from_msg_time(m.header().stamp())};
            for (std::size_t k = 0; k < m.counter_names().size() && k < m.counter_values().size(); ++k)
              r.counters.emplace_back(m.counter_names()[k], m.counter_values()[k]);
            run_.on_component_status(r);
          });
    if (params_.score_associations)
      associations_in_ = create_subscription<swarmsight_msgs::msg::DetectionArray>(
          topics::kAssociations, QosPreset::kEvent,
          [this](const swarmsight_msgs::msg::DetectionArray& m, const MessageInfo& info) {
            // Only the leader's drift_estimator speaks here: the sender must be
            // a drone's container, and the run takes it only from a drone
            // whose drift_estimator is active.
            const std::optional<uint32_t> sender = sender_drone(info);
            if (!sender || *sender >= drones_.size())
              return drop("not_from_drone", "associations of frame " + std::to_string(m.seq()) + " from participant " +
                                                info.sender_text());
            std::vector<std::int64_t> targets;
            targets.reserve(m.detections().size());
            for (const auto& d : m.detections()) targets.push_back(d.target_id());
            count(run_.on_associations(*sender, m.observer_id(), m.seq(), targets),
                  "associations of frame " + std::to_string(m.seq()) + " of drone " + std::to_string(m.observer_id()));
          });
    log()->info("scenario '{}' ({} drones, seed {}), mode {}, speed {}x, detections {}, fidelity {}", sc.name(), n,
                sc.header.seed, mode, params_.speed, params_.detections, sc.header.fidelity);
    create_timer(params_.step_period_s, [this] {
      run_.set_drop_total(drops().total());
      run_.tick(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
    });
  }

  std::string summary() const override { return run_.summary(); }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    const sim::WorldSimCounters& c = run_.counters();
    return {{"ticks", static_cast<uint64_t>(run_.world().ticks())},
            {"detections_published", c.detections_published},
            {"corrections", c.corrections},
            {"yaw_commands", c.yaw_commands}};
  }

 private:
  struct Drone {
    std::string frame;
    std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> vio_out;
    std::shared_ptr<Publisher<nav_msgs::msg::Path>> path_out;
    std::shared_ptr<Publisher<sensor_msgs::msg::PointCloud2>> cloud_out;
    std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_in;
    std::shared_ptr<Subscription<swarmsight_msgs::msg::YawCommand>> yaw_in;
    std::shared_ptr<Publisher<px4_msgs::msg::VehicleOdometry>> px4_out;  ///< vio_output: px4
    std::shared_ptr<Publisher<px4_msgs::msg::VehicleStatus>> px4_status_out;
    double px4_status_t = -1e300;
  };

  /// Was `info` written by the participant of drone `id` (the container's bind_senders)?
  bool from_drone(const MessageInfo& info, int id, const char* what) {
    if (id >= 0 && sent_by_drone(info, static_cast<uint32_t>(id))) return true;
    drop("not_from_drone",
         std::string(what) + " of drone " + std::to_string(id) + " from participant " + info.sender_text());
    return false;
  }

  /// Counts an input the run refused (reason "" = taken).
  void count(const common::Status& s, const std::string& what) {
    if (!s.ok()) drop(s.with_context(what));
  }

  void on_corrected(int i, const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const double t = from_msg_time(m.header().stamp());
    count(run_.on_corrected(i, t, Eigen::Vector3d(p.x(), p.y(), p.z())),
          "corrected odometry of drone " + std::to_string(i) + " at " + std::to_string(t) +
              " s (NaN/Inf, or no VIO sample of the last 2 s with its stamp)");
  }

  // ---- sim::WorldSimOutputs: the run's outputs as messages ----------------------
  void clock(double t) override {
    rosgraph_msgs::msg::Clock c;
    c.clock(to_msg_time(t));
    clock_out_->publish(c);
  }
  void vio(const sim::VioSample& v, double stamp) override {
    Drone& d = drones_[static_cast<std::size_t>(v.drone)];
    const auto& noise = run_.scenario().vio.position_noise;
    if (!d.px4_out) return static_cast<void>(d.vio_out->publish(sim::vio_odometry(v, stamp, noise)));
    // A simulated PX4: µs stamps on the sim clock (they come back through
    // px4_bridge within the run's 1 µs match), offboard from the start
    // (px4_bridge forwards nothing here: no user set-points in a launch).
    d.px4_out->publish(sim::px4_odometry(v, stamp, noise));
    if (stamp - d.px4_status_t < 0.2) return;
    px4_msgs::msg::VehicleStatus st;
    st.timestamp(sim::px4_stamp_us(stamp));
    st.arming_state(2);
    st.nav_state(14);
    st.nav_state_user_intention(14);
    d.px4_status_out->publish(st);
    d.px4_status_t = stamp;
  }
  void truth(uint32_t drone, const sim::DroneTruth& tr, double stamp, uint64_t seq, double flight_yaw) override {
    truth_out_->publish(sim::truth_state(drone, tr, stamp, seq, flight_yaw));
  }
  void detections(uint32_t observer, double stamp, uint64_t seq, const std::vector<sim::SimDetection>& z,
                  bool anonymous) override {
    if (det_out_) det_out_->publish(sim::detection_array(observer, stamp, seq, z, anonymous));
  }
  void path(std::size_t i, const std::vector<sim::TrajectorySample>& plan, const Eigen::Vector3d& shift, double stamp,
            double clock_offset) override {
    Drone& d = drones_[i];
    if (d.path_out) d.path_out->publish(sim::planned_path(plan, shift, d.frame, stamp, clock_offset));
  }
  void cloud(std::size_t i, const std::vector<Eigen::Vector3d>& points_vio, double stamp) override {
    drones_[i].cloud_out->publish(sim::xyz_cloud(points_vio, drones_[i].frame, stamp));
  }
  bool has_cloud(std::size_t i) const override { return drones_[i].cloud_out != nullptr; }

  /// Every per-drone reader of the simulator's outputs matched; else what is missing.
  std::string missing_readers() const override {
    const std::size_t n = drones_.size();
    std::string missing;
    for (std::size_t i = 0; i < n; ++i) {
      const Drone& d = drones_[i];
      const std::size_t vio_readers = d.px4_out ? d.px4_out->matched() : d.vio_out->matched();
      if (vio_readers < 1) missing += "no VIO reader of drone " + std::to_string(i) + "; ";
      if (d.path_out && d.path_out->matched() < 1) missing += "no path reader of drone " + std::to_string(i) + "; ";
      if (d.cloud_out && d.cloud_out->matched() < 1)
        missing += "no obstacle reader of drone " + std::to_string(i) + "; ";
    }
    // Not the detection readers: only the leader's drift_estimator has one
    // (standby_detections), and the leader is elected on this clock. The
    // start gate checks that the leader's reader matched this writer.
    // Rendered perception: every drone's camera_sim must hear the ground truth.
    if (params_.detections == "rendered" && params_.mode != "vio" && truth_out_->matched() < n)
      missing += std::to_string(truth_out_->matched()) + " of " + std::to_string(n) + " ground-truth readers; ";
    return missing;
  }

  WorldSimParams params_;
  std::vector<Drone> drones_;  // before run_: its outputs use them
  sim::WorldSimRun run_;
  std::shared_ptr<Publisher<rosgraph_msgs::msg::Clock>> clock_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DroneState>> truth_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DetectionArray>> det_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ObservationTask>> tasks_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::TaskStatus>> status_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DetectionArray>> associations_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ComponentStatus>> comp_status_in_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::WorldSim, "world_sim")
