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
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/runtime/participant_identity.hpp"
#include "swarmsight/runtime/qos.hpp"

namespace swarmsight::runtime {

/// DDS Security (OMG DDS Security 1.1 builtin plugins, built into Debian's
/// Fast DDS): PKI-DH authentication, Access-Permissions access control,
/// AES-GCM-GMAC encryption. `scripts/make_security.sh` makes every file;
/// docs/security.md explains them. A path may contain `{id}`, replaced by the
/// participant's drone id (the container's --drone-id), so one config serves
/// every drone: `identity_certificate: sec/drone_{id}/cert.pem`. Relative
/// paths are relative to the working directory. When enabled, every file must
/// be readable at start-up, else the participant is not created and the error
/// names the key and the path.
struct SecurityConfig {
  bool enabled = false;
  std::string identity_ca;           ///< PEM: the CA that signed every identity certificate
  std::string identity_certificate;  ///< PEM: this participant's certificate (CN=drone_<id>)
  std::string private_key;           ///< PEM: its private key
  std::string permissions_ca;        ///< PEM: the CA that signed governance and permissions
  std::string governance;            ///< S/MIME-signed governance XML (domain and topic rules)
  std::string permissions;           ///< S/MIME-signed permissions XML (this participant's grant)

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "", "use DDS Security (authentication, access control, encryption)");
    v("identity_ca", identity_ca, "", "identity CA certificate (PEM); {id} = drone id");
    v("identity_certificate", identity_certificate, "", "this participant's certificate (PEM); {id} = drone id");
    v("private_key", private_key, "", "this participant's private key (PEM); {id} = drone id");
    v("permissions_ca", permissions_ca, "", "permissions CA certificate (PEM); {id} = drone id");
    v("governance", governance, "", "signed governance document (S/MIME); {id} = drone id");
    v("permissions", permissions, "", "signed permissions document (S/MIME); {id} = drone id");
  }
  void check(params::Validator& v) const {
    if (!enabled) return;
    const std::pair<const char*, const std::string*> files[] = {
        {"identity_ca", &identity_ca}, {"identity_certificate", &identity_certificate},
        {"private_key", &private_key}, {"permissions_ca", &permissions_ca},
        {"governance", &governance},   {"permissions", &permissions}};
    for (const auto& [key, path] : files)
      if (path->empty()) v.fail_rule(key, "\"\"", "a file path (required when enabled: true)");
  }
};

/// The Fast DDS participant properties of `sec` for drone `drone_id`
/// (dds.sec.* = file: URIs of absolute paths); empty when disabled. Throws
/// params::ParamError naming the key and the path of a missing or unreadable file.
std::vector<std::pair<std::string, std::string>> security_properties(const SecurityConfig& sec, uint32_t drone_id);

}  // namespace swarmsight::runtime

// `security:` is a nested map inside `dds:`; params.hpp reads flat fields only,
// so these two specialisations load it (unknown keys and wrong types are errors
// as everywhere) and list it in generated docs as security.<key>.
namespace swarmsight::params {
template <>
inline void YamlReader::operator()(const char* key, runtime::SecurityConfig& value, const char* /*unit*/,
                                   const char* /*doc*/, const Rule& /*rule*/) {
  known_.insert(key);
  if (!node_ || !node_.IsMap()) return;
  const YAML::Node n = node_[key];
  if (!n) return;
  if (!n.IsMap() && !n.IsNull()) throw ParamError(owner_ + ": parameter '" + key + "' must be a YAML map");
  value = load<runtime::SecurityConfig>(n, owner_ + "." + key);
}
template <>
inline void DocCollector::operator()(const char* key, runtime::SecurityConfig& value, const char* /*unit*/,
                                     const char* /*doc*/, const Rule& /*rule*/) {
  DocCollector inner;
  value.visit(inner);
  for (auto r : inner.rows) {
    r.key = std::string(key) + "." + r.key;
    rows.push_back(std::move(r));
  }
}
}  // namespace swarmsight::params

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
  /// for a swarm on one host). A lower bound: with a loopback initial peer
  /// and `swarm_size` set, the range grows to cover the whole swarm
  /// (initial_peers_range()).
  int max_initial_peers_range = 32;
  /// Participants of the whole swarm on this domain, every role counted
  /// (drones, simulator, cameras, tools); 0 = not known. `swarmsight swarm`
  /// and `swarmsight launch` set it (`swarmsight container --swarm-size`).
  /// It sizes the unicast probing on one host and is what the container's
  /// discovery check compares its known peers with.
  int swarm_size = 0;
  /// [s] after start, a container that knows fewer swarmsight peers than
  /// swarm_size - 1 warns on the console and on /swarm/status.
  double discovery_grace_s = 5.0;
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
  /// UDP socket send/receive buffers [B] (0 = OS default). Large samples
  /// (depth images ~0.6–0.9 MB) arrive as ~14 fragments each; with the
  /// default ~200 KB buffer a burst overflows it. The kernel caps the value at
  /// net.core.rmem_max / wmem_max: raise those on a drone (docs/perception.md).
  int socket_buffer_bytes = 4 << 20;
  /// Shared-memory segment per participant [B] (Fast DDS default 512 KB is
  /// smaller than one VGA depth image, which then falls back to UDP).
  int shm_segment_bytes = 16 << 20;
  SecurityConfig security;  ///< `security:` map (DDS Security; off by default)

  template <class V>
  void visit(V& v) {
    v("domain_id", domain_id, "", "DDS domain id", params::range(0, 232));
    v("transport", transport, "", "transport", params::one_of({"udp", "shm", "udp+shm"}));
    v("interfaces", interfaces, "", "UDP interface whitelist (IPv4 addresses)");
    v("initial_peers", initial_peers, "", "unicast discovery peers (IPv4 addresses)");
    v("max_initial_peers_range", max_initial_peers_range, "", "participant ids probed per peer",
      params::range(1, 250));
    v("swarm_size", swarm_size, "", "participants of the swarm, all roles (0 = unknown)",
      params::range(0, 100000));
    v("discovery_grace_s", discovery_grace_s, "s", "time to discover the swarm before warning",
      params::range(0.1, 3600));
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
    v("socket_buffer_bytes", socket_buffer_bytes, "B", "UDP socket buffers (0 = OS default)",
      params::range(0, 1 << 30));
    v("shm_segment_bytes", shm_segment_bytes, "B", "shared-memory segment size (0 = Fast DDS default)",
      params::range(0, 1 << 30));
    v("security", security, "", "DDS Security (see SecurityConfig)");
  }
  void check(params::Validator& v) const {
    if (announcement_period_s * 2.0 > lease_duration_s)
      v.fail_rule("announcement_period_s", std::to_string(announcement_period_s),
                  "<= lease_duration_s / 2 (a peer must announce at least twice per lease)");
  }

  QosTuning qos_tuning() const;
};

/// Simple discovery on one host (docs/networking.md, "Discovery at scale").
/// Fast DDS gives the k-th participant of a domain on a host the unicast
/// ports 7410 + 250·domain + 2k (metatraffic) and +1 (user data): the first
/// free ones, found by trying k = 0, 1, ... Unicast discovery reaches a peer
/// only if its k is probed, so the probing range must cover every participant
/// id in use on the host. Ids past 119 leave the domain's block of 250 ports
/// (they would take the next domain's ports and be probed by its
/// participants), and no port may pass 65535.
inline constexpr int kFirstUnicastPort = 7410;        ///< Fast DDS PB + d1 (metatraffic unicast, id 0, domain 0)
inline constexpr int kPortsPerDomain = 250;           ///< Fast DDS DG
inline constexpr int kIdsPerDomainBlock = 120;        ///< ids 0..119: user port 7411 + 2·119 = 7649 < 7650
/// Participant ids probed beyond swarm_size: tools that join a launched swarm
/// (record, ros2 topic echo, test observers, a second launcher's probe).
inline constexpr int kSpareParticipantIds = 8;

/// How many participants one host can hold on `domain` with well-known
/// ports: min(120, ids whose user port stays <= 65535).
int host_participant_capacity(int domain);

/// The participant-id probing range for `cfg` on `domain`: at least
/// max_initial_peers_range; with swarm_size > 0 and a loopback initial peer
/// (the swarm shares this host), swarm_size + kSpareParticipantIds, capped at
/// host_participant_capacity(domain). Throws params::ParamError naming
/// dds.swarm_size when the swarm cannot fit on one host on that domain.
int initial_peers_range(const DdsConfig& cfg, int domain);

/// Watches discovery against the configured swarm size (pure; time passed
/// in). After `grace_s` a participant that knows fewer than swarm_size - 1
/// swarmsight peers is incomplete: update() returns a warning the first time,
/// whenever the count changes while incomplete, and every `repeat_s`; and one
/// line when it becomes complete again.
class DiscoveryCheck {
 public:
  DiscoveryCheck(int swarm_size, double grace_s, double repeat_s = 10.0)
      : expected_(swarm_size > 0 ? swarm_size - 1 : 0), grace_s_(grace_s), repeat_s_(repeat_s) {}
  struct Verdict {
    enum class Level { kNone, kWarn, kInfo } level = Level::kNone;
    std::string message;
  };
  /// t_s: seconds since start; peers_known: live swarmsight peers.
  Verdict update(double t_s, size_t peers_known);
  bool enabled() const { return expected_ > 0; }
  size_t expected_peers() const { return expected_; }
  size_t peers_known() const { return known_; }
  /// Past the grace time and short of the expected peers.
  bool incomplete() const { return incomplete_; }

 private:
  size_t expected_;
  double grace_s_, repeat_s_;
  size_t known_ = 0;
  bool incomplete_ = false;
  bool warned_ = false;
  size_t warned_count_ = 0;
  double last_warn_s_ = 0.0;
};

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
