#include "hostile_peer.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "swarmsight/common/topic_names.hpp"
#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::testing {

namespace {
using runtime::QosPreset;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kMark = "hostile";

std::string ns(int i, const char* rel) { return "/drone_" + std::to_string(i) + std::string(rel).substr(1); }

builtin_interfaces::msg::Time stamp_of(double t) {
  // to_msg_time of a time outside int32 seconds still gives some stamp: both
  // ends of the wire range are what an attacker can send.
  builtin_interfaces::msg::Time s;
  if (!std::isfinite(t) || t > 2.1e9) {
    s.sec(std::numeric_limits<int32_t>::max());
    s.nanosec(999999999u);
  } else if (t < -2.1e9) {
    s.sec(std::numeric_limits<int32_t>::min());
    s.nanosec(0);
  } else {
    s = runtime::to_msg_time(t);
  }
  return s;
}
}  // namespace

struct HostilePeer::Writers {
  explicit Writers(TestParticipant& tp, int drones)
      : states(tp, topics::kStates, QosPreset::kState),
        detections(tp, topics::kDetections, QosPreset::kEvent),
        snapshots(tp, topics::kFilterSnapshot, QosPreset::kSnapshot),
        leader(tp, topics::kLeader, QosPreset::kReliableState),
        drift(tp, topics::kDrift, QosPreset::kReliableState),
        tasks(tp, topics::kObservationTasks, QosPreset::kCommand),
        task_status(tp, topics::kTaskStatus, QosPreset::kEvent),
        clock_probe(tp, topics::kClock, QosPreset::kClock) {
    for (int i = 0; i < drones; ++i) {
      vio.push_back(
          std::make_unique<Injector<nav_msgs::msg::Odometry>>(tp, ns(i, topics::kVioOdometry), QosPreset::kSensor));
      odom.push_back(
          std::make_unique<Injector<nav_msgs::msg::Odometry>>(tp, ns(i, topics::kOdometry), QosPreset::kViz));
      path.push_back(
          std::make_unique<Injector<nav_msgs::msg::Path>>(tp, ns(i, topics::kPlannedPath), QosPreset::kSensor));
      cloud.push_back(
          std::make_unique<Injector<sensor_msgs::msg::PointCloud2>>(tp, ns(i, topics::kObstacles), QosPreset::kSensor));
      depth.push_back(
          std::make_unique<Injector<sensor_msgs::msg::Image>>(tp, ns(i, topics::kDepthImage), QosPreset::kSensor));
      info.push_back(
          std::make_unique<Injector<sensor_msgs::msg::CameraInfo>>(tp, ns(i, topics::kCameraInfo), QosPreset::kSensor));
      yaw.push_back(std::make_unique<Injector<swarmsight_msgs::msg::YawCommand>>(tp, ns(i, topics::kYawCommand),
                                                                                 QosPreset::kCommand));
    }
  }
  Injector<swarmsight_msgs::msg::DroneState> states;
  Injector<swarmsight_msgs::msg::DetectionArray> detections;
  Injector<swarmsight_msgs::msg::FilterSnapshot> snapshots;
  Injector<swarmsight_msgs::msg::LeaderState> leader;
  Injector<swarmsight_msgs::msg::DriftEstimate> drift;
  Injector<swarmsight_msgs::msg::ObservationTask> tasks;
  Injector<swarmsight_msgs::msg::TaskStatus> task_status;
  std::vector<std::unique_ptr<Injector<nav_msgs::msg::Odometry>>> vio, odom;
  std::vector<std::unique_ptr<Injector<nav_msgs::msg::Path>>> path;
  std::vector<std::unique_ptr<Injector<sensor_msgs::msg::PointCloud2>>> cloud;
  std::vector<std::unique_ptr<Injector<sensor_msgs::msg::Image>>> depth;
  std::vector<std::unique_ptr<Injector<sensor_msgs::msg::CameraInfo>>> info;
  std::vector<std::unique_ptr<Injector<swarmsight_msgs::msg::YawCommand>>> yaw;
  Probe<rosgraph_msgs::msg::Clock> clock_probe;
};

HostilePeer::HostilePeer(int drones, uint32_t seed, std::optional<uint32_t> as_drone)
    : drones_(drones),
      as_drone_(as_drone),
      rng_(seed),
      tp_(as_drone ? "hostile_drone_" + std::to_string(*as_drone) : "hostile_peer", {},
          as_drone ? runtime::ParticipantIdentity{*as_drone, false, "drone"}
                   : runtime::ParticipantIdentity{9999, false, "tool"}),
      w_(std::make_unique<Writers>(tp_, drones)) {}
HostilePeer::~HostilePeer() = default;

double HostilePeer::clock() const {
  const auto s = w_->clock_probe.samples();
  return s.empty() ? -1.0 : runtime::from_msg_time(s.back().clock());
}

void HostilePeer::count(const std::string& topic, bool ok) {
  if (ok)
    ++written_[topic];
  else
    ++refused_;
}

void HostilePeer::round(double t) {
  // The values every numeric field cycles through.
  const double bad[] = {kNan, kInf, -kInf, 1e300, -1e300, 0.0, 5e-324};
  const double bad_t[] = {t + 1e6, t - 1e6, kInf, -1.0, 0.0, t};       // far future, far past, ...
  const uint32_t ids[] = {0u, 1u, 4u, 77u, 0xFFFFFFFFu, 0x7FFFFFFFu};  // honest, unknown, "-1"
  std::uniform_int_distribution<size_t> pick(0, 1000);
  auto any = [&](const auto& arr) { return arr[pick(rng_) % (sizeof(arr) / sizeof(arr[0]))]; };
  // The id a sample claims to come from: any for an outsider, its own for an insider.
  auto me = [&](uint32_t other) { return as_drone_ ? *as_drone_ : other; };

  // /swarm/states: NaN/inf fields, unknown and "negative" ids, far stamps, duplicates.
  for (int k = 0; k < 12; ++k) {
    swarmsight_msgs::msg::DroneState m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(any(bad_t)));
    m.drone_id(me(any(ids)));
    m.seq(++seq_);
    m.pose().position().x(k % 2 ? any(bad) : 1.0);
    m.pose().position().y(any(bad));
    m.pose().orientation().w(k % 3 ? 1.0 : 0.0);  // some zero quaternions
    m.velocity().x(any(bad));
    m.yaw(any(bad));
    m.flight_yaw(any(bad));
    count(topics::kStates, w_->states.publish(m));
    count(topics::kStates, w_->states.publish(m));  // a duplicate
  }
  // /swarm/detections: empty, huge, NaN, unknown / negative targets, duplicate targets.
  for (int k = 0; k < 4; ++k) {
    swarmsight_msgs::msg::DetectionArray m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(k == 0 ? t : any(bad_t)));
    m.observer_id(me(any(ids)));
    m.seq(++seq_);
    const size_t n = k == 0 ? 0 : k == 1 ? 3000 : 8;
    for (size_t j = 0; j < n; ++j) {
      swarmsight_msgs::msg::Detection d;
      d.target_id(j % 4 == 0 ? -7 : j % 4 == 1 ? 1 : j % 4 == 2 ? 1 : 1000000);  // negative, duplicate, unknown
      d.position_body().x(j % 2 ? any(bad) : 1.0);
      d.position_body().y(0.0);
      d.position_body().z(0.0);
      for (int c = 0; c < 9; ++c) d.covariance()[c] = c % 4 == 0 ? (j % 3 ? 0.01 : any(bad)) : (j % 5 ? 0.0 : -1.0);
      d.confidence(static_cast<float>(any(bad)));
      m.detections().push_back(d);
    }
    count(topics::kDetections, w_->detections.publish(m));
  }
  // /swarm/filter_snapshot: wrong dimension, NaN, term 2^63, duplicate ids.
  for (int k = 0; k < 4; ++k) {
    swarmsight_msgs::msg::FilterSnapshot m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(t));
    m.leader_id(me(static_cast<uint32_t>(k % 2)));
    m.leader_term(k == 0 ? (uint64_t{1} << 63) : k == 1 ? ~uint64_t{0} : 3);
    m.seq(++seq_);
    m.drone_ids({0, 1, 2, 3});
    if (k == 3) m.drone_ids({0, 0, 1, 2});
    m.drift(std::vector<double>(k == 2 ? 7 : 12, k == 2 ? 0.0 : kNan));  // 7: not 3n
    m.covariance_upper(std::vector<double>(k == 2 ? 5 : 78, 1.0));
    m.last_time(std::vector<double>(4, t));
    m.last_position(std::vector<double>(12, 0.0));
    count(topics::kFilterSnapshot, w_->snapshots.publish(m));
  }
  // /swarm/leader: term 2^63 (and 2^64 - 1, whose +1 wraps) for an honest and an unknown id.
  for (const uint32_t id : {1u, 77u, 0u}) {
    swarmsight_msgs::msg::LeaderState m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(t));
    m.leader_id(me(id));
    m.term(id == 77u ? ~uint64_t{0} : (uint64_t{1} << 63));
    m.members({0, 1, 2, 3, 77});
    count(topics::kLeader, w_->leader.publish(m));
  }
  // /swarm/drift: NaN drifts, negative covariance, term 2^63 with a plausible but false drift.
  for (int k = 0; k < 3; ++k) {
    swarmsight_msgs::msg::DriftEstimate m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(t));
    m.leader_id(me(0));
    m.leader_term(k == 2 ? (uint64_t{1} << 63) : 1);
    m.seq(k == 2 ? 1 : (uint64_t{1} << 62) + seq_);
    for (int i = 0; i < drones_ + 1; ++i) {
      swarmsight_msgs::msg::DroneDrift d;
      d.drone_id(i < drones_ ? static_cast<uint32_t>(i) : 0xFFFFFFFFu);
      d.drift().x(k == 2 ? 50.0 : any(bad));
      for (int c = 0; c < 9; ++c) d.covariance()[c] = c % 4 == 0 ? (k == 1 ? -1.0 : 0.01) : 0.0;
      m.drifts().push_back(d);
    }
    count(topics::kDrift, w_->drift.publish(m));
  }
  // /swarm/observation_tasks and /swarm/task_status: NaN, unknown ids, bad codes, term 2^63.
  for (int k = 0; k < 4; ++k) {
    swarmsight_msgs::msg::ObservationTask m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(t));
    m.task_id(++seq_);
    m.leader_id(me(k % 2 ? 0u : 77u));
    m.leader_term(k == 0 ? (uint64_t{1} << 63) : 1);
    m.observer_id(static_cast<uint32_t>(k % drones_));
    m.target_id(k == 1 ? 0xFFFFFFFFu : static_cast<uint32_t>((k + 1) % drones_));
    m.desired_yaw(any(bad));
    m.turn_time(any(bad));
    m.hold_time(any(bad));
    m.target_position().x(any(bad));
    m.expires(stamp_of(any(bad_t)));
    count(topics::kObservationTasks, w_->tasks.publish(m));
    swarmsight_msgs::msg::TaskStatus s;
    s.header().frame_id(kMark);
    s.header().stamp(stamp_of(t));
    s.task_id(k == 0 ? 0 : ~uint64_t{0});
    s.leader_id(0);
    s.leader_term(k == 1 ? (uint64_t{1} << 63) : 1);
    s.observer_id(me(0xFFFFFFFFu));
    s.status(static_cast<uint8_t>(k == 2 ? 200 : 1 + k % 4));
    s.reason(static_cast<uint8_t>(k == 3 ? 250 : 0));
    s.detail(std::string(k == 0 ? 100000 : 3, 'x'));
    count(topics::kTaskStatus, w_->task_status.publish(s));
  }
  // Per-drone topics: VIO and corrected odometry, planned paths, obstacle
  // clouds whose fields disagree with their data, depth images claiming
  // 100 MB, camera infos of zeros and NaN, yaw commands of NaN.
  for (int i = 0; i < drones_; ++i) {
    const size_t ui = static_cast<size_t>(i);
    nav_msgs::msg::Odometry o;
    o.header().frame_id(kMark);
    o.header().stamp(stamp_of(any(bad_t)));
    o.pose().pose().position().x(any(bad));
    o.pose().pose().orientation().w(any(bad));
    count(ns(i, topics::kVioOdometry), w_->vio[ui]->publish(o));
    count(ns(i, topics::kOdometry), w_->odom[ui]->publish(o));

    nav_msgs::msg::Path p;
    p.header().frame_id(kMark);
    for (int k = 0; k < 3; ++k) {
      geometry_msgs::msg::PoseStamped ps;
      ps.header().stamp(stamp_of(k == 1 ? any(bad_t) : t - k));  // non-increasing and far stamps
      ps.pose().position().x(any(bad));
      p.poses().push_back(ps);
    }
    count(ns(i, topics::kPlannedPath), w_->path[ui]->publish(p));
    count(ns(i, topics::kPlannedPath), w_->path[ui]->publish(nav_msgs::msg::Path{}));  // empty

    for (int k = 0; k < 3; ++k) {
      sensor_msgs::msg::PointCloud2 c;
      c.header().frame_id(kMark);
      c.header().stamp(stamp_of(t));
      c.height(k == 0 ? 0xFFFFFFFFu : 1);
      c.width(k == 1 ? 100000000u : 4);
      c.point_step(k == 2 ? 4 : 12);  // 3 floats declared in 4 bytes
      c.row_step(k == 0 ? 0 : 48);
      for (const char* name : {"x", "y", "z"}) {
        sensor_msgs::msg::PointField f;
        f.name(name);
        f.offset(k == 2 ? 1000 : 0);  // beyond the point
        f.datatype(k == 1 ? 99 : 7);  // 7 = FLOAT32, 99 = no such type
        f.count(1);
        c.fields().push_back(f);
      }
      c.data(std::vector<uint8_t>(k == 1 ? 16 : 48, 0xFF));  // 0xFFFFFFFF floats are NaN
      count(ns(i, topics::kObstacles), w_->cloud[ui]->publish(c));
    }
    sensor_msgs::msg::Image img;
    img.header().frame_id(kMark);
    img.header().stamp(stamp_of(t));
    img.height(10000);
    img.width(2500);
    img.step(10000);  // 100 MB claimed
    img.encoding(pick(rng_) % 2 ? "32FC1" : "no-such-encoding");
    img.data(std::vector<uint8_t>(64, 0));
    count(ns(i, topics::kDepthImage), w_->depth[ui]->publish(img));
    sensor_msgs::msg::CameraInfo ci;
    ci.header().frame_id(kMark);
    ci.width(0);
    ci.height(0);
    for (int k = 0; k < 9; ++k) ci.k()[k] = any(bad);
    count(ns(i, topics::kCameraInfo), w_->info[ui]->publish(ci));
    swarmsight_msgs::msg::YawCommand y;
    y.header().frame_id(kMark);
    y.header().stamp(stamp_of(t));
    y.yaw(any(bad));
    y.task_id(1);
    count(ns(i, topics::kYawCommand), w_->yaw[ui]->publish(y));
  }
}

void HostilePeer::flood_states(double t, double rate_hz, double seconds) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  std::uniform_int_distribution<uint32_t> id(100000, 200000);
  uint64_t k = 0;
  while (clock::now() - start < std::chrono::duration<double>(seconds)) {
    swarmsight_msgs::msg::DroneState m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(k % 2 ? t : kNan));
    m.drone_id(as_drone_ ? *as_drone_ : (k % 3 ? id(rng_) : 1u));
    m.seq(++seq_);
    m.pose().position().x(kNan);
    m.pose().orientation().w(1.0);
    count(topics::kStates, w_->states.publish(m));
    ++k;
    // Paced, not synchronised: the flood's rate (10 kHz) is the point.
    std::this_thread::sleep_until(start + period * static_cast<double>(k));
  }
}

void HostilePeer::invent_drones(double t, int n) {
  for (int k = 0; k < n; ++k) {
    swarmsight_msgs::msg::DroneState m;
    m.header().frame_id(kMark);
    m.header().stamp(stamp_of(t));
    m.drone_id(1000u + static_cast<uint32_t>(k));
    m.seq(++seq_);
    m.pose().position().x(200.0 + k);
    m.pose().position().z(1.5);
    m.pose().orientation().w(1.0);
    count(topics::kStates, w_->states.publish(m));
  }
}

}  // namespace swarmsight::testing
