#pragma once
// The container's DDS participant: transport, discovery and liveliness settings
// from the `dds:` section of a container config. The default keeps every byte
// on loopback (UDPv4 with interface whitelist 127.0.0.1, builtin transports off,
// unicast-only discovery through initial peer 127.0.0.1); a real deployment sets
// `interfaces:` and `initial_peers:` (or a discovery server) for its radio.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/runtime/qos.hpp"

namespace swarmsight::runtime {

struct DdsConfig {
  int domain_id = 0;                  ///< DDS domain; env SWARMSIGHT_DOMAIN_ID overrides
  std::string transport = "udp";      ///< udp | shm | udp+shm
  /// Interface whitelist for UDP (addresses). Default loopback only; set the
  /// radio's address on a drone. Empty = all interfaces (never in tests).
  std::vector<std::string> interfaces{"127.0.0.1"};
  /// Unicast discovery peers. With no multicast on loopback these are how
  /// participants find each other; on a radio, the peers' addresses.
  std::vector<std::string> initial_peers{"127.0.0.1"};
  /// Participant ids probed per initial peer (Fast DDS default 4 is too few
  /// for a swarm on one host).
  int max_initial_peers_range = 32;
  /// Multicast discovery (SPDP); off on loopback, on for a radio that supports it.
  bool multicast_discovery = false;
  double lease_duration_s = 2.0;      ///< a dead peer is noticed after this [s] (Fast DDS default 20 s)
  double announcement_period_s = 0.5; ///< participant announcements [s] (< lease/3)
  double heartbeat_period_s = 0.1;    ///< reliable writers' heartbeat [s]
  double state_lifespan_s = 0.5;
  double command_lifespan_s = 3.0;
  double snapshot_bytes_per_s = 400000; ///< flow controller of the filter snapshot [B/s]
  std::string discovery = "simple";   ///< simple | client (Fast DDS discovery server)
  std::vector<std::string> discovery_servers{"127.0.0.1:11811"};  ///< ip:port, primary first
  /// Testing only: Fast DDS's test UDP transport dropping this percentage of
  /// all outgoing datagrams at random (seeded).
  double loss_percent = 0.0;
  int loss_seed = 1;

  template <class V>
  void visit(V& v) {
    v("domain_id", domain_id, "", "DDS domain id", params::range(0, 232));
    v("transport", transport, "", "transport", params::one_of({"udp", "shm", "udp+shm"}));
    v("interfaces", interfaces, "", "UDP interface whitelist (IPv4 addresses)");
    v("initial_peers", initial_peers, "", "unicast discovery peers (IPv4 addresses)");
    v("max_initial_peers_range", max_initial_peers_range, "", "participant ids probed per peer",
      params::range(1, 250));
    v("multicast_discovery", multicast_discovery, "", "use SPDP multicast");
    v("lease_duration_s", lease_duration_s, "s", "participant lease", params::range(0.2, 600));
    v("announcement_period_s", announcement_period_s, "s", "participant announcement period",
      params::range(0.05, 300));
    v("heartbeat_period_s", heartbeat_period_s, "s", "reliable writer heartbeat", params::range(0.005, 30));
    v("state_lifespan_s", state_lifespan_s, "s", "lifespan of swarm states", params::range(0.01, 60));
    v("command_lifespan_s", command_lifespan_s, "s", "lifespan of commands", params::range(0.01, 600));
    v("snapshot_bytes_per_s", snapshot_bytes_per_s, "B/s", "snapshot flow controller", params::range(1000, 1e9));
    v("discovery", discovery, "", "discovery mechanism", params::one_of({"simple", "client"}));
    v("discovery_servers", discovery_servers, "", "discovery servers ip:port, primary first");
    v("loss_percent", loss_percent, "%", "TESTING: random datagram loss", params::range(0, 100));
    v("loss_seed", loss_seed, "", "TESTING: loss RNG seed", params::range(0, 1 << 30));
  }
  void check(params::Validator& v) const {
    if (announcement_period_s * 2.0 > lease_duration_s)
      v.fail_rule("announcement_period_s", std::to_string(announcement_period_s),
                  "<= lease_duration_s / 2 (a peer must announce at least twice per lease)");
  }

  QosTuning qos_tuning() const;
};

/// What a participant announces in USER_DATA, read back by leader election
/// and tools: "enclave=/;swarmsight.drone_id=<id>;swarmsight.can_lead=<0|1>;".
struct ParticipantIdentity {
  uint32_t drone_id = 0;
  bool can_lead = true;
  std::string role = "drone";  ///< drone | sim | tool
};
std::vector<uint8_t> encode_user_data(const ParticipantIdentity& id);
/// Parses USER_DATA; nullopt if it is not a swarmsight participant.
std::optional<ParticipantIdentity> decode_user_data(const std::vector<uint8_t>& data);

/// Builds the participant QoS (transport, discovery, lease, flow controller,
/// USER_DATA). Throws params::ParamError for an invalid address.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const DdsConfig& cfg, const std::string& name,
                                                             const ParticipantIdentity& id);

/// Creates the participant (domain from cfg, or SWARMSIGHT_DOMAIN_ID when set).
/// Throws std::runtime_error with the reason on failure.
eprosima::fastdds::dds::DomainParticipant* create_participant(
    const DdsConfig& cfg, const std::string& name, const ParticipantIdentity& id,
    eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);

/// Effective domain id (env SWARMSIGHT_DOMAIN_ID overrides the config).
int effective_domain_id(const DdsConfig& cfg);

}  // namespace swarmsight::runtime
