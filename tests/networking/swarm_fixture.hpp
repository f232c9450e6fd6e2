#pragma once
// A ContainerTest with the swarm of swarm_harness.hpp: n drone containers, a
// loss-free observer participant (recorders for leader, drift, snapshots and
// status) and a world participant (see start_world).
#include <signal.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "container_test.hpp"
#include "swarm_harness.hpp"

namespace swarmsight::testing::net {

using namespace std::chrono_literals;

class SwarmTest : public ContainerTest {
 protected:
  void TearDown() override {
    if (world_) world_->stop();
    world_.reset();
    ContainerTest::TearDown();
  }

  /// Starts drones 1..n with `config` and the observer.
  void start_swarm(uint32_t n, const std::string& config, runtime::DdsConfig observer_cfg = {}) {
    config_path_ = write_config("drone.yaml", config);
    observer_ = std::make_unique<TestParticipant>("observer", observer_cfg);
    leader_ = std::make_unique<Recorder<LeaderState>>(*observer_, runtime::topics::kLeader,
                                                      runtime::QosPreset::kReliableState);
    drift_ = std::make_unique<Recorder<DriftEstimate>>(*observer_, runtime::topics::kDrift,
                                                       runtime::QosPreset::kReliableState);
    snapshots_ = std::make_unique<Recorder<FilterSnapshot>>(*observer_, runtime::topics::kFilterSnapshot,
                                                            runtime::QosPreset::kSnapshot);
    status_ = std::make_unique<StatusBoard>(*observer_);
    for (uint32_t id = 1; id <= n; ++id) {
      ids_.push_back(id);
      index_[id] = start_drone(id, config_path_);
    }
  }
  /// The world on its own plain participant, or (on_observer) on the
  /// observer's: a lossy world must be the process's only participant with
  /// Fast DDS's test transport next to no other one -- a second, lossy
  /// participant next to the observer now and then discovered nobody at all
  /// (4 of ~12 test processes).
  /// drift = false: no VIO drift until world_->start_drift() (see swarm_harness.hpp).
  void start_world(int seed = 1, bool frames = true, bool on_observer = false, bool drift = true) {
    if (!on_observer) world_tp_ = std::make_unique<TestParticipant>("world");
    world_ = std::make_unique<World>(on_observer ? *observer_ : *world_tp_, ids_, static_cast<uint32_t>(seed));
    world_->auto_frames = frames;
    world_->start(drift);
  }
  void kill9(uint32_t id) { group_.signal(index_.at(id), SIGKILL); }
  void restart(uint32_t id) {
    status_->reset_drone(id);
    index_[id] = start_drone(id, config_path_);
  }
  pid_t pid_of(uint32_t id) const { return group_.children().at(index_.at(id)).pid; }

  /// Waits for one leader whose announcement lists `members` drones.
  std::optional<LeaderState> wait_leader(size_t members, std::chrono::milliseconds deadline) {
    std::optional<LeaderState> l;
    wait_until(
        [&] {
          const auto v = leader_->samples();
          if (v.empty()) return false;
          l = v.back().msg;
          return l->members().size() == members;
        },
        deadline);
    if (l && l->members().size() != members) return std::nullopt;
    return l;
  }
  /// The newest drift estimate (nullopt before the first).
  std::optional<DriftEstimate> last_drift() const {
    const auto v = drift_->samples();
    if (v.empty()) return std::nullopt;
    return v.back().msg;
  }

  std::string config_path_;
  std::vector<uint32_t> ids_;
  std::map<uint32_t, size_t> index_;
  std::unique_ptr<TestParticipant> observer_, world_tp_;
  std::unique_ptr<Recorder<LeaderState>> leader_;
  std::unique_ptr<Recorder<DriftEstimate>> drift_;
  std::unique_ptr<Recorder<FilterSnapshot>> snapshots_;
  std::unique_ptr<StatusBoard> status_;
  std::unique_ptr<World> world_;
};

}  // namespace swarmsight::testing::net
