#pragma once
// The networking tests' swarm: real `swarmsight container` processes (one per
// drone: leader_election + drift_estimator + localization_corrector) and the
// test process as the world around them, publishing every drone's
// /swarm/states at 20 Hz and detection frames at 4 Hz over DDS, and probing
// /swarm/leader, /swarm/drift, /swarm/filter_snapshot and /swarm/status.
//
// The flight: drones 1..n in a line along y, 3 m apart, all at 1 m/s along x
// (constant relative geometry, every neighbour in range). VIO drift grows
// linearly with the distance travelled at a different rate per drone (1-2.5%
// of the distance, alternating in sign), so after 10 s the true relative drift
// of neighbours is ~0.3-0.5 m: an estimate that stopped tracking it fails the
// bounds of the tests.
// Drift is zero when the world starts (tests start it after a leader is
// elected, so the filter's zero prior at a drone's first state is right) or,
// with start(/*drift=*/false), until start_drift(): a drone joins the filter
// at the first state the leader RECEIVES, which under loss can be seconds
// after the world started (a late-matched /swarm/states reader), and a drift
// grown meanwhile against a zero-variance prior is a wrong prior, not
// tracking (issue 17: loss30 failed so, docs/networking.md).
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include <functional>
#include <optional>
#include <tuple>

#include "test_support.hpp"

namespace swarmsight::testing::net {

using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DriftEstimate;
using swarmsight_msgs::msg::DroneState;
using swarmsight_msgs::msg::FilterSnapshot;
using swarmsight_msgs::msg::LeaderState;
using Clock = std::chrono::steady_clock;

/// Seconds of the system clock (what containers stamp with).
double wall_now();

struct Flight {
  double t_start = 0.0;  ///< [s] wall time the world started
  double t_drift = 0.0;  ///< [s] wall time the drift starts to grow (t_start, later, or +inf: not yet)
  Eigen::Vector3d p0(uint32_t id) const { return {0.0, 3.0 * (static_cast<double>(id) - 1.0), 1.0}; }
  Eigen::Vector3d v() const { return {1.0, 0.0, 0.0}; }
  Eigen::Vector3d rate(uint32_t id) const;  ///< drift per metre travelled
  Eigen::Vector3d p_true(uint32_t id, double t) const { return p0(id) + v() * (t - t_start); }
  Eigen::Vector3d drift(uint32_t id, double t) const { return rate(id) * v().norm() * std::max(0.0, t - t_drift); }
  Eigen::Vector3d p_vio(uint32_t id, double t) const { return p_true(id, t) + drift(id, t); }
};

/// Every sample of one topic with its arrival time (steady clock).
template <class Msg>
class Recorder : public eprosima::fastdds::dds::DataReaderListener {
 public:
  struct Sample {
    Clock::time_point received;
    Msg msg;
  };
  Recorder(TestParticipant& tp, const std::string& ros_topic, runtime::QosPreset preset) : tp_(tp) {
    eprosima::fastdds::dds::TypeSupport type(new typename msgs::Traits<Msg>::PubSubType());
    auto* topic = tp.topics().get(runtime::dds_topic_name(ros_topic), type);
    reader_ = tp.subscriber()->create_datareader(topic, runtime::reader_qos(preset), this,
                                                 eprosima::fastdds::dds::StatusMask::data_available());
  }
  ~Recorder() override {
    reader_->set_listener(nullptr);
    tp_.subscriber()->delete_datareader(reader_);
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    Msg m;
    eprosima::fastdds::dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (si.valid_data) {
        const auto now = Clock::now();
        std::lock_guard<std::mutex> l(mu_);
        if (keep_) samples_.push_back({now, m});
        ++count_;
        if (on_sample_) on_sample_(now, m);
        if (on_sample_timed_)
          on_sample_timed_(now, si.source_timestamp.seconds() + si.source_timestamp.nanosec() * 1e-9, wall_now(), m);
      }
  }
  std::vector<Sample> samples() const {
    std::lock_guard<std::mutex> l(mu_);
    return samples_;
  }
  size_t count() const {
    std::lock_guard<std::mutex> l(mu_);
    return count_;
  }
  /// Long runs: count only, or hand every sample to a callback (under the lock).
  void keep(bool k) {
    std::lock_guard<std::mutex> l(mu_);
    keep_ = k;
  }
  void on_sample(std::function<void(Clock::time_point, const Msg&)> fn) {
    std::lock_guard<std::mutex> l(mu_);
    on_sample_ = std::move(fn);
  }
  /// Also the writer's source timestamp and the system time of the take [s]
  /// (one clock for every process on this host: the split of a latency).
  void on_sample_timed(std::function<void(Clock::time_point, double source_s, double received_s, const Msg&)> fn) {
    std::lock_guard<std::mutex> l(mu_);
    on_sample_timed_ = std::move(fn);
  }
  void clear() {
    std::lock_guard<std::mutex> l(mu_);
    samples_.clear();
  }

 private:
  TestParticipant& tp_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  mutable std::mutex mu_;
  std::vector<Sample> samples_;
  size_t count_ = 0;
  bool keep_ = true;
  std::function<void(Clock::time_point, const Msg&)> on_sample_;
  std::function<void(Clock::time_point, double, double, const Msg&)> on_sample_timed_;
};

/// The latest counters every container reports on /swarm/status, by
/// (drone, component instance, counter name); a counter keeps its maximum
/// (status is best effort: an older sample may arrive late).
class StatusBoard : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit StatusBoard(TestParticipant& tp);
  ~StatusBoard() override;
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override;
  /// 0 when never reported. `pid_epoch`: values reported since the last reset_drone().
  uint64_t get(uint32_t drone, const std::string& component, const std::string& counter) const;
  /// Forget a drone's counters (it restarted: its counters start again from 0).
  void reset_drone(uint32_t drone);
  std::map<std::string, uint64_t> all(uint32_t drone, const std::string& component) const;

 private:
  TestParticipant& tp_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  mutable std::mutex mu_;
  std::map<std::tuple<uint32_t, std::string, std::string>, uint64_t> values_;
};

/// The world: states of every live drone at 20 Hz, detection frames at 4 Hz
/// (round-robin observer, its live line neighbours as named targets, image
/// time 0.1 s before the newest state, noise sigma 0.1 m per axis).
class World {
 public:
  World(TestParticipant& tp, std::vector<uint32_t> ids, uint32_t seed);
  ~World();
  /// drift = false: VIO without drift until start_drift().
  void start(bool drift = true);
  /// The drift starts growing now (after start(false)).
  void start_drift();
  void stop();
  void set_alive(uint32_t id, bool alive);
  Flight flight() const {
    std::lock_guard<std::mutex> l(mu_);
    return flight_;
  }
  uint64_t states_sent() const { return states_sent_; }
  uint64_t frames_sent() const { return frames_sent_; }
  /// Wall time stamp of the last frame published, and a callback on every frame (benchmarks).
  void on_frame(std::function<void(uint64_t seq, Clock::time_point sent)> fn) { on_frame_ = std::move(fn); }
  /// A frame of `observer` seeing its live neighbours at image time t_img.
  std::optional<DetectionArray> make_frame(uint32_t observer, double t_img);
  bool publish_frame(const DetectionArray& f);
  std::atomic<bool> auto_frames{true};  ///< false: states only (until the swarm is up; benchmarks send their own)
  double frame_period_s = 0.25;
  double sigma = 0.1;

 private:
  void loop();
  TestParticipant& tp_;
  std::vector<uint32_t> ids_;
  std::set<uint32_t> alive_;
  mutable std::mutex mu_;
  Flight flight_;  ///< under mu_ (the test thread moves t_drift)
  std::mt19937 rng_;  ///< used by make_frame only (world thread or the caller, not both)
  uint64_t frame_seq_ = 0;
  Injector<DroneState> states_;
  Injector<DetectionArray> frames_;
  std::atomic<bool> run_{false};
  std::thread thread_;
  std::atomic<uint64_t> states_sent_{0}, frames_sent_{0};
  std::function<void(uint64_t, Clock::time_point)> on_frame_;
};

/// How good one drift estimate is against the truth.
struct EstimateCheck {
  bool finite = false;         ///< every drift and covariance entry finite
  bool covariance_ok = false;  ///< symmetric, non-negative diagonal (0 at a drone's first state), < 100 m^2
  size_t drones = 0;
  double max_rel_error = INFINITY;  ///< [m] max over line neighbours of |(d_i - d_j) - true|
  double max_rel_truth = 0.0;       ///< [m] max true relative drift of neighbours (VIO-only error)
};
EstimateCheck check_estimate(const DriftEstimate& m, const Flight& f);

/// A per-drone config: leader_election + drift_estimator + localization_corrector.
/// `estimator_extra`: more drift_estimator params (", key: value" pairs).
std::string swarm_config(double loss_percent = 0.0, int loss_seed = 1, const std::string& dds_extra = "",
                         const std::string& extra_components = "", const std::string& estimator_extra = "");

/// Leader with the highest term among the samples (nullopt if none).
std::optional<LeaderState> newest_leader(const std::vector<Recorder<LeaderState>::Sample>& v);


}  // namespace swarmsight::testing::net
