#include "swarmsight/runtime/participant.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include <arpa/inet.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/flowcontrol/FlowControllerDescriptor.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "swarmsight/common/net_address.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;

namespace {
Duration_t seconds(double s) {
  const auto sec = static_cast<int32_t>(s);
  return Duration_t(sec, static_cast<uint32_t>((s - sec) * 1e9));
}

void check_ipv4(const std::string& field, const std::string& a) {
  in_addr tmp{};
  if (inet_pton(AF_INET, a.c_str(), &tmp) != 1)
    throw params::ParamError("dds: parameter '" + field + "' = " + a + " violates rule: an IPv4 address");
}

rtps::Locator_t udp_locator(const std::string& ip, uint32_t port) {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(l, ip);
  l.port = port;
  return l;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> security_properties(const SecurityConfig& sec, uint32_t drone_id) {
  if (!sec.enabled) return {};
  params::Validator v("dds.security");
  sec.check(v);  // a hand-built config gets the same rules as a loaded one
  // One config for every drone: "{id}" -> the drone id.
  auto expand = [drone_id](std::string p) {
    for (size_t at; (at = p.find("{id}")) != std::string::npos;) p.replace(at, 4, std::to_string(drone_id));
    return p;
  };
  // Fast DDS reports a missing file only as a failed participant creation;
  // checked here, the error names the key and the path.
  auto uri = [&](const char* key, const std::string& raw) {
    const std::string path = expand(raw);
    std::ifstream f(path);
    if (!f || f.peek() == std::ifstream::traits_type::eof()) {
      const std::string why = !f ? std::strerror(errno) : std::string("empty file");
      throw params::ParamError("dds.security: parameter '" + std::string(key) + "' = " + path +
                               " violates rule: a readable file (" + why + ")");
    }
    char buf[PATH_MAX];
    const std::string abs = ::realpath(path.c_str(), buf) ? std::string(buf) : path;
    return "file://" + abs;  // Fast DDS: "file://" + path; an absolute path gives file:///...
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", uri("identity_ca", sec.identity_ca)},
      {auth + "identity_certificate", uri("identity_certificate", sec.identity_certificate)},
      {auth + "private_key", uri("private_key", sec.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", uri("permissions_ca", sec.permissions_ca)},
      {access + "governance", uri("governance", sec.governance)},
      {access + "permissions", uri("permissions", sec.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

QosTuning DdsConfig::qos_tuning() const {
  QosTuning t;
  t.heartbeat_period_s = heartbeat_period_s;
  t.state_lifespan_s = state_lifespan_s;
  t.command_lifespan_s = command_lifespan_s;
  return t;
}

int host_participant_capacity(int domain) {
  // The user unicast port of id k: kFirstUnicastPort + 1 + 250·domain + 2k <= 65535.
  const int below_65536 = (65535 - (kFirstUnicastPort + 1) - kPortsPerDomain * domain) / 2 + 1;
  return std::max(0, std::min(kIdsPerDomainBlock, below_65536));
}

int initial_peers_range(const DdsConfig& cfg, int domain) {
  int range = cfg.max_initial_peers_range;
  if (cfg.swarm_size <= 0) return range;
  bool on_this_host = false;
  for (const auto& a : cfg.initial_peers) on_this_host |= a.rfind("127.", 0) == 0;
  if (!on_this_host) return range;  // a radio: one drone per address, its few ids are probed already
  const int capacity = host_participant_capacity(domain);
  if (cfg.swarm_size > capacity)
    throw params::ParamError(
        "dds: parameter 'swarm_size' = " + std::to_string(cfg.swarm_size) + " violates rule: at most " +
        std::to_string(capacity) + " participants on one host on domain " + std::to_string(domain) +
        " (Fast DDS's well-known ports of a domain hold 120 participant ids, and none may pass 65535; "
        "run a larger swarm on several hosts or domains)");
  return std::max(range, std::min(capacity, cfg.swarm_size + kSpareParticipantIds));
}

DiscoveryCheck::Verdict DiscoveryCheck::update(double t_s, size_t peers_known) {
  Verdict v;
  known_ = peers_known;
  if (!enabled() || t_s < grace_s_) return v;
  if (known_ >= expected_) {
    if (incomplete_ && warned_) {
      v.level = Verdict::Level::kInfo;
      v.message = "discovery complete: knows all " + std::to_string(expected_) + " peers of the swarm of " +
                  std::to_string(expected_ + 1) + " (after " + std::to_string(static_cast<int>(t_s)) + " s)";
    }
    incomplete_ = false;
    return v;
  }
  incomplete_ = true;
  if (!warned_ || known_ != warned_count_ || t_s - last_warn_s_ >= repeat_s_) {
    warned_ = true;
    warned_count_ = known_;
    last_warn_s_ = t_s;
    v.level = Verdict::Level::kWarn;
    v.message = "discovery incomplete: knows " + std::to_string(known_) + " of " + std::to_string(expected_) +
                " peers of the swarm of " + std::to_string(expected_ + 1) + " (dds.swarm_size) after " +
                std::to_string(static_cast<int>(t_s)) +
                " s; missing peers are not probed (dds.swarm_size / max_initial_peers_range too small?), "
                "not started, or their datagrams are lost";
  }
  return v;
}

std::vector<uint8_t> encode_user_data(const ParticipantIdentity& id) {
  // "enclave=/;" first: ROS 2 tools read the enclave from USER_DATA.
  const std::string s = "enclave=/;swarmsight.role=" + id.role + ";swarmsight.drone_id=" +
                        std::to_string(id.drone_id) + ";swarmsight.can_lead=" + (id.can_lead ? "1" : "0") + ";";
  return {s.begin(), s.end()};
}

std::optional<ParticipantIdentity> decode_user_data(const std::vector<uint8_t>& data) {
  const std::string s(data.begin(), data.end());
  ParticipantIdentity id;
  bool have_id = false;
  std::stringstream ss(s);
  std::string kv;
  while (std::getline(ss, kv, ';')) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    try {
      if (k == "swarmsight.drone_id") {
        const unsigned long n = std::stoul(v);
        if (n > 0xffffffffUL) return std::nullopt;
        id.drone_id = static_cast<uint32_t>(n);
        have_id = true;
      } else if (k == "swarmsight.can_lead") {
        id.can_lead = v == "1";
      } else if (k == "swarmsight.role") {
        id.role = v;
      }
    } catch (const std::exception&) {
      return std::nullopt;  // malformed: not one of ours
    }
  }
  if (!have_id) return std::nullopt;
  return id;
}

int effective_domain_id(const DdsConfig& cfg) {
  if (const char* env = std::getenv("SWARMSIGHT_DOMAIN_ID")) {
    try {
      const int d = std::stoi(env);
      if (d >= 0 && d <= 232) return d;
    } catch (const std::exception&) {
    }
    throw params::ParamError(std::string("environment SWARMSIGHT_DOMAIN_ID = ") + env +
                             " violates rule: an integer in [0, 232]");
  }
  return cfg.domain_id;
}

dds::DomainParticipantQos participant_qos(const DdsConfig& cfg, const std::string& name,
                                          const ParticipantIdentity& id) {
  for (const auto& a : cfg.interfaces) check_ipv4("interfaces", a);
  for (const auto& a : cfg.initial_peers) check_ipv4("initial_peers", a);

  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  q.user_data().data_vec(encode_user_data(id));

  // Transports: never the builtin ones (they add multicast on every interface).
  q.transport().use_builtin_transports = false;
  const bool want_udp = cfg.transport == "udp" || cfg.transport == "udp+shm";
  const bool want_shm = cfg.transport == "shm" || cfg.transport == "udp+shm";
  if (want_shm) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    if (cfg.shm_segment_bytes > 0) shm->segment_size(static_cast<uint32_t>(cfg.shm_segment_bytes));
    q.transport().user_transports.push_back(shm);
  }
  if (want_udp) {
    std::shared_ptr<eprosima::fastdds::rtps::SocketTransportDescriptor> udp;
    if (cfg.loss_percent > 0.0) {
      // Test transport: drop a random fraction of every outgoing datagram. A
      // random filter, not the percentage counters: those drop deterministically
      // every k-th message and can stall a reliable stream forever.
      auto t = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
      auto rng = std::make_shared<std::mt19937>(static_cast<uint32_t>(cfg.loss_seed) * 2654435761u + id.drone_id);
      auto mu = std::make_shared<std::mutex>();
      const double p = cfg.loss_percent / 100.0;
      t->messages_filter_ = [rng, mu, p](rtps::CDRMessage_t&) {
        std::lock_guard<std::mutex> lock(*mu);
        return std::uniform_real_distribution<double>(0.0, 1.0)(*rng) < p;
      };
      udp = t;
    } else {
      udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    }
    udp->maxInitialPeersRange = static_cast<uint32_t>(initial_peers_range(cfg, effective_domain_id(cfg)));
    if (cfg.socket_buffer_bytes > 0) {
      udp->sendBufferSize = static_cast<uint32_t>(cfg.socket_buffer_bytes);
      udp->receiveBufferSize = static_cast<uint32_t>(cfg.socket_buffer_bytes);
    }
    for (const auto& a : cfg.interfaces) udp->interfaceWhiteList.push_back(a);
    q.transport().user_transports.push_back(udp);
  }

  auto& b = q.wire_protocol().builtin;
  b.discovery_config.leaseDuration = seconds(cfg.lease_duration_s);
  b.discovery_config.leaseDuration_announcementperiod = seconds(cfg.announcement_period_s);
  // Announce quickly at start so start-up discovery takes ~100 ms, not a period.
  b.discovery_config.initial_announcements.count = 10;
  b.discovery_config.initial_announcements.period = seconds(0.05);
  // A busy port moves the participant to the next id (port + 2), at most
  // mutation_tries times (default 100: the 102nd participant of a host
  // would fail); allow every id of the domain's block.
  b.mutation_tries = static_cast<uint32_t>(kIdsPerDomainBlock);

  if (want_udp) {
    if (!cfg.multicast_discovery) {
      // Unicast-only metatraffic on the whitelisted address (port 0 = Fast DDS
      // picks the well-known port for this participant id).
      b.metatrafficMulticastLocatorList.clear();
      b.metatrafficUnicastLocatorList.clear();
      b.avoid_builtin_multicast = true;
      if (!cfg.interfaces.empty()) {
        b.metatrafficUnicastLocatorList.push_back(udp_locator(cfg.interfaces.front(), 0));
        q.wire_protocol().default_unicast_locator_list.push_back(udp_locator(cfg.interfaces.front(), 0));
      }
    }
    for (const auto& a : cfg.initial_peers) b.initialPeersList.push_back(udp_locator(a, 0));
  }

  if (cfg.discovery == "client") {
    b.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    uint32_t server_id = 0;
    for (const auto& s : cfg.discovery_servers) {
      const std::string why = common::ipv4_port_error(s);
      if (!why.empty())
        throw params::ParamError("dds: parameter 'discovery_servers' = " + s + " violates rule: ip:port, " + why);
      const auto colon = s.rfind(':');
      const std::string ip = s.substr(0, colon);
      const int port = std::stoi(s.substr(colon + 1));
      rtps::RemoteServerAttributes server;
      // `fast-discovery-server -i N` uses the default prefix with id N.
      rtps::get_server_client_default_guidPrefix(static_cast<int>(server_id++), server.guidPrefix);
      server.metatrafficUnicastLocatorList.push_back(udp_locator(ip, static_cast<uint32_t>(port)));
      b.discovery_config.m_DiscoveryServers.push_back(server);
    }
  }

  for (auto& [k, v] : security_properties(cfg.security, id.drone_id)) q.properties().properties().emplace_back(k, v);

  auto fc = std::make_shared<eprosima::fastdds::rtps::FlowControllerDescriptor>();
  fc->name = kSnapshotFlowController;
  fc->period_ms = 100;
  fc->max_bytes_per_period = static_cast<int32_t>(cfg.snapshot_bytes_per_s / 10.0);
  q.flow_controllers().push_back(fc);
  return q;
}

dds::DomainParticipant* create_participant(const DdsConfig& cfg, const std::string& name,
                                           const ParticipantIdentity& id,
                                           dds::DomainParticipantListener* listener) {
  const auto qos = participant_qos(cfg, name, id);
  const int domain = effective_domain_id(cfg);
  auto* p = dds::DomainParticipantFactory::get_instance()->create_participant(
      domain, qos, listener, dds::StatusMask::none());  // discovery callbacks need no mask
  if (!p) throw std::runtime_error("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain));
  return p;
}

}  // namespace swarmsight::runtime
