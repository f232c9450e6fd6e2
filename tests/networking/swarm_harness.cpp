#include "swarm_harness.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace swarmsight::testing::net {

namespace dds = eprosima::fastdds::dds;

double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Eigen::Vector3d Flight::rate(uint32_t id) const {
  // 1-2.5% of the distance (a VIO heading/scale error), alternating in sign.
  static const Eigen::Vector3d r[] = {{0.02, -0.012, 0.002}, {-0.016, 0.02, -0.002}, {0.012, 0.016, 0.0},
                                      {-0.02, -0.008, 0.002}, {0.008, -0.02, -0.001}, {-0.012, 0.012, 0.001}};
  return r[(id - 1) % 6];
}

// ---- StatusBoard -------------------------------------------------------------
StatusBoard::StatusBoard(TestParticipant& tp) : tp_(tp) {
  dds::TypeSupport type(new msgs::Traits<ComponentStatus>::PubSubType());
  auto* topic = tp.topics().get(runtime::dds_topic_name(runtime::topics::kStatus), type);
  reader_ = tp.subscriber()->create_datareader(topic, runtime::reader_qos(runtime::QosPreset::kStatus), this,
                                               dds::StatusMask::data_available());
}
StatusBoard::~StatusBoard() {
  reader_->set_listener(nullptr);
  tp_.subscriber()->delete_datareader(reader_);
}
void StatusBoard::on_data_available(dds::DataReader* r) {
  ComponentStatus m;
  dds::SampleInfo si;
  while (r->take_next_sample(&m, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (!si.valid_data) continue;
    std::lock_guard<std::mutex> l(mu_);
    const size_t n = std::min(m.counter_names().size(), m.counter_values().size());
    for (size_t k = 0; k < n; ++k) {
      auto& v = values_[{m.drone_id(), m.component_name(), m.counter_names()[k]}];
      v = std::max(v, m.counter_values()[k]);
    }
  }
}
uint64_t StatusBoard::get(uint32_t drone, const std::string& component, const std::string& counter) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = values_.find({drone, component, counter});
  return it == values_.end() ? 0 : it->second;
}
void StatusBoard::reset_drone(uint32_t drone) {
  std::lock_guard<std::mutex> l(mu_);
  for (auto it = values_.begin(); it != values_.end();)
    it = std::get<0>(it->first) == drone ? values_.erase(it) : std::next(it);
}
std::map<std::string, uint64_t> StatusBoard::all(uint32_t drone, const std::string& component) const {
  std::lock_guard<std::mutex> l(mu_);
  std::map<std::string, uint64_t> out;
  for (const auto& [k, v] : values_)
    if (std::get<0>(k) == drone && std::get<1>(k) == component) out[std::get<2>(k)] = v;
  return out;
}

// ---- World ---------------------------------------------------------------------
World::World(TestParticipant& tp, std::vector<uint32_t> ids, uint32_t seed)
    : tp_(tp), ids_(std::move(ids)), alive_(ids_.begin(), ids_.end()), rng_(seed),
      states_(tp, runtime::topics::kStates, runtime::QosPreset::kState),
      frames_(tp, runtime::topics::kDetections, runtime::QosPreset::kEvent) {}

World::~World() { stop(); }

void World::start(bool drift) {
  {
    std::lock_guard<std::mutex> l(mu_);
    flight_.t_start = wall_now();
    flight_.t_drift = drift ? flight_.t_start : INFINITY;
  }
  run_ = true;
  thread_ = std::thread([this] { loop(); });
}

void World::start_drift() {
  std::lock_guard<std::mutex> l(mu_);
  flight_.t_drift = wall_now();
}

void World::stop() {
  run_ = false;
  if (thread_.joinable()) thread_.join();
}

void World::set_alive(uint32_t id, bool alive) {
  std::lock_guard<std::mutex> l(mu_);
  if (alive)
    alive_.insert(id);
  else
    alive_.erase(id);
}

void World::loop() {
  const auto period = std::chrono::milliseconds(50);
  auto next = Clock::now();
  uint64_t tick = 0;
  size_t observer_k = 0;
  const int frame_every = std::max(1, static_cast<int>(std::lround(frame_period_s / 0.05)));
  while (run_) {
    std::set<uint32_t> alive;
    Flight flight;
    {
      std::lock_guard<std::mutex> l(mu_);
      alive = alive_;
      flight = flight_;
    }
    const double t = wall_now();
    for (uint32_t id : alive) {
      DroneState s;
      s.header().stamp(runtime::to_msg_time(t));
      s.header().frame_id("drone_" + std::to_string(id) + "/odom");
      s.drone_id(id);
      s.seq(tick);
      const Eigen::Vector3d p = flight.p_vio(id, t);
      s.pose().position().x(p.x());
      s.pose().position().y(p.y());
      s.pose().position().z(p.z());
      s.pose().orientation().w(1.0);
      // The VIO velocity drifts like the position (once the drift runs).
      const Eigen::Vector3d v =
          flight.v() + (t > flight.t_drift ? Eigen::Vector3d(flight.rate(id) * flight.v().norm())
                                           : Eigen::Vector3d::Zero().eval());
      s.velocity().x(v.x());
      s.velocity().y(v.y());
      s.velocity().z(v.z());
      s.can_lead(true);
      states_.publish(s);
      ++states_sent_;
    }
    if (auto_frames && tick % frame_every == 0 && tick > 0 && alive.size() >= 2) {
      // Round-robin observer among the live drones.
      std::vector<uint32_t> live(alive.begin(), alive.end());
      const uint32_t obs = live[observer_k++ % live.size()];
      if (auto f = make_frame(obs, t - 0.1)) {
        const auto sent = Clock::now();
        frames_.publish(*f);
        ++frames_sent_;
        if (on_frame_) on_frame_(f->seq(), sent);
      }
    }
    ++tick;
    next += period;
    std::this_thread::sleep_until(next);  // the world's own 20 Hz rate, not a synchronisation
  }
}

std::optional<DetectionArray> World::make_frame(uint32_t obs, double t_img) {
  std::set<uint32_t> alive;
  Flight flight;
  {
    std::lock_guard<std::mutex> l(mu_);
    alive = alive_;
    flight = flight_;
  }
  std::normal_distribution<double> g(0.0, sigma);
  DetectionArray f;
  f.header().stamp(runtime::to_msg_time(t_img));
  f.header().frame_id("drone_" + std::to_string(obs) + "/camera");
  f.observer_id(obs);
  f.seq(++frame_seq_);
  for (uint32_t j : {obs - 1, obs + 1}) {
    if (!alive.count(j)) continue;
    swarmsight_msgs::msg::Detection d;
    d.target_id(static_cast<int32_t>(j));
    // Identity attitude: body frame = W axes.
    const Eigen::Vector3d z =
        flight.p_true(j, t_img) - flight.p_true(obs, t_img) + Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
    d.position_body().x(z.x());
    d.position_body().y(z.y());
    d.position_body().z(z.z());
    for (int k = 0; k < 9; ++k) d.covariance()[k] = (k % 4 == 0) ? sigma * sigma : 0.0;
    d.confidence(1.0f);
    f.detections().push_back(d);
  }
  if (f.detections().empty()) return std::nullopt;
  return f;
}

bool World::publish_frame(const DetectionArray& f) {
  ++frames_sent_;
  return frames_.publish(f);
}

// ---- checks ----------------------------------------------------------------------
EstimateCheck check_estimate(const DriftEstimate& m, const Flight& f) {
  EstimateCheck c;
  const double t = runtime::from_msg_time(m.header().stamp());
  std::map<uint32_t, Eigen::Vector3d> d;
  c.finite = true;
  c.covariance_ok = true;
  for (const auto& dd : m.drifts()) {
    const Eigen::Vector3d x(dd.drift().x(), dd.drift().y(), dd.drift().z());
    Eigen::Matrix3d P;
    for (int k = 0; k < 9; ++k) P(k / 3, k % 3) = dd.covariance()[k];
    if (!x.allFinite() || !P.allFinite()) c.finite = false;
    if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-9 || P.diagonal().minCoeff() < 0.0 ||
        P.diagonal().maxCoeff() > 100.0)
      c.covariance_ok = false;
    d[dd.drone_id()] = x;
  }
  c.drones = d.size();
  c.max_rel_error = 0.0;
  for (const auto& [i, xi] : d) {
    auto it = d.find(i + 1);
    if (it == d.end()) continue;
    const Eigen::Vector3d truth = f.drift(i, t) - f.drift(i + 1, t);
    c.max_rel_error = std::max(c.max_rel_error, ((xi - it->second) - truth).norm());
    c.max_rel_truth = std::max(c.max_rel_truth, truth.norm());
  }
  if (!c.finite) c.max_rel_error = INFINITY;
  return c;
}

std::string swarm_config(double loss_percent, int loss_seed, const std::string& dds_extra,
                         const std::string& extra_components, const std::string& estimator_extra) {
  std::ostringstream s;
  s << "container: {leader: election, status_period_s: 0.25}\n"
    << "dds: {loss_percent: " << loss_percent << ", loss_seed: " << loss_seed << dds_extra << "}\n"
    << "components:\n"
    << "  - component: leader_election\n"
    << "  - component: drift_estimator\n"
    // A random walk of 0.063 m per sqrt(m) covers the flight's drift of up to
    // 2.5% of the distance over the tens of metres of a test.
    << "    params: {q_distance: [0.004, 0.004, 0.001], q_time: [1.0e-5, 1.0e-5, 1.0e-6]" << estimator_extra << "}\n"
    << "  - component: localization_corrector\n"
    << extra_components;
  return s.str();
}

std::optional<LeaderState> newest_leader(const std::vector<Recorder<LeaderState>::Sample>& v) {
  std::optional<LeaderState> best;
  for (const auto& s : v)
    if (!best || s.msg.term() > best->term()) best = s.msg;
  return best;
}

}  // namespace swarmsight::testing::net
