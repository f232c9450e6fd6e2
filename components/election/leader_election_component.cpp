// leader_election: decides, on every drone, which one runs the leader-only
// components (drift filter, yaw planner). The live set comes from DDS
// participant discovery (USER_DATA: drone id, can_lead) with a short lease;
// the rule is in election.hpp.
//
//   @component leader_election
//   in:  /swarm/leader   swarmsight_msgs/LeaderState  [reliable_state]
//   out: /swarm/leader   swarmsight_msgs/LeaderState  [reliable_state]  (while leader)
//   in:  participant discovery (the container's participant)
//   shares: leader_election.leader  election::ElectedLeader  (blackboard; read by the corrector and executor)
//   @endcomponent
//
// On a change it calls the container's set_leader(leader, term), which
// activates or deactivates every leader-only component of this container.
#include <cmath>

#include "swarmsight/election/elected_leader.hpp"
#include "swarmsight/election/election.hpp"
#include "swarmsight/election/leader_election_params.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

using election::LeaderElectionParams;  // include/swarmsight/election/leader_election_params.hpp

class LeaderElection : public Component {
 public:
  explicit LeaderElection(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<LeaderElectionParams>()),
        // A simulated clock that has not started yet has no time to start the
        // grace from: evaluate() starts it at the first time the clock gives.
        election_(drone_id(), context().can_lead, clock().started() ? now() : NAN, params_.startup_grace_s,
                  swarmsight::TermBoundParams{params_.term_slack, params_.min_election_interval_s}) {
    share(election::kElectedLeader, elected_, "election::ElectedLeader");
    out_ = create_publisher<swarmsight_msgs::msg::LeaderState>(topics::kLeader, QosPreset::kReliableState);
    in_ = create_subscription<swarmsight_msgs::msg::LeaderState>(
        topics::kLeader, QosPreset::kReliableState,
        [this](const swarmsight_msgs::msg::LeaderState& m, const MessageInfo& info) {
          if (info.from_self) return;
          if (!sent_by_drone(info, m.leader_id()))
            return drop("leader_sender_mismatch", "LeaderState of drone_" + std::to_string(m.leader_id()) +
                                                      " from participant " + info.sender_text());
          // Proof that the sender is up, even before its discovery event runs:
          // our first drain is posted when the reader is made, so at start it
          // runs before the participant events queued after it, and a drone
          // that counted the announcing leader as gone would take over with a
          // higher term and depose it (seen at 4x: 2-4 terms at every start).
          // The hub is the authority: a peer that left is no longer in it.
          if (const auto who = discovery().identity_of(info.sender); who && who->role == "drone")
            election_.peer_up(info.sender_text(), {who->drone_id, who->can_lead});
          if (!election_.on_announcement(m.leader_id(), m.term(), now()))
            return drop("term_jump", "LeaderState of drone_" + std::to_string(m.leader_id()) + " with term " +
                                         std::to_string(m.term()) + " beyond the bound " +
                                         std::to_string(election_.term_limit(now())));
          evaluate();
        });
    // Discovery events arrive on a Fast DDS thread: hand them to our executor.
    discovery().subscribe([this](const PeerEvent& e) { executor().post([this, e] { on_peer(e); }); });
    create_timer(params_.evaluate_period_s, [this] { evaluate(); });
    create_timer(params_.announce_period_s, [this] { announce(); });
  }

  std::string summary() const override {
    const auto& d = election_.current();
    std::string who = d.is_leader ? "this drone is leader" : d.leader_id ? "following drone_" + std::to_string(*d.leader_id) : "no leader";
    return who + " (term " + std::to_string(d.term) + ", " + std::to_string(election_.changes()) + " changes)";
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    const auto& d = election_.current();
    return {{"term", d.term},
            {"is_leader", d.is_leader},
            {"has_leader", d.leader_id.has_value()},
            {"leader_id", d.leader_id.value_or(0)},  // valid when has_leader
            {"changes", election_.changes()}};
  }

 private:
  void on_peer(const PeerEvent& e) {
    if (!e.identity || e.identity->role != "drone") return;  // simulator, tools, ROS 2 nodes
    if (e.kind == PeerEvent::Kind::kDiscovered) {
      election_.peer_up(e.guid_prefix, {e.identity->drone_id, e.identity->can_lead});
    } else {
      election_.peer_down(e.guid_prefix);
      log()->info("drone_{} {}", e.identity->drone_id, e.kind == PeerEvent::Kind::kDropped ? "lost (lease expired)" : "left");
    }
    evaluate();
  }

  void evaluate() {
    if (!election_.grace_started() && clock().started()) election_.start_grace(now());
    const auto before = election_.current();
    const auto d = election_.evaluate(now());
    if (d.is_leader == before.is_leader && d.leader_id == before.leader_id && d.term == before.term) return;
    elected_->set(d.leader_id, d.term);
    if (d.is_leader)
      log()->info("became leader (term {})", d.term);
    else if (d.leader_id)
      log()->info("following drone_{} (term {})", *d.leader_id, d.term);
    else
      log()->warn("no leader");
    if (d.is_leader != before.is_leader || (d.is_leader && d.term != before.term)) context().set_leader(d.is_leader, d.term);
    if (d.is_leader) announce();
  }

  void announce() {
    const auto& d = election_.current();
    if (!d.is_leader) return;
    swarmsight_msgs::msg::LeaderState m;
    m.header().stamp(to_msg_time(now()));
    m.leader_id(drone_id());
    m.term(d.term);
    m.members(election_.live_members());
    out_->publish(m);
  }

  LeaderElectionParams params_;
  std::shared_ptr<election::ElectedLeader> elected_ = std::make_shared<election::ElectedLeader>();
  election::Election election_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::LeaderState>> out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::LeaderState>> in_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::LeaderElection, "leader_election")
