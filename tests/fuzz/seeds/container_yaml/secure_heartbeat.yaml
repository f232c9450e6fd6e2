# The heartbeat container (heartbeat.yaml) with DDS Security: authentication
# (PKI-DH), access control (signed governance + per-drone permissions) and
# AES-GCM encryption of discovery, liveliness and every topic. One file for
# every drone: {id} is the container's --drone-id. See docs/security.md.
#
#   scripts/make_security.sh out/security --drones "1 2 3 4" --tools recorder
#   build/bin/swarmsight container --drone-id 1 --config config/containers/secure_heartbeat.yaml
#   build/bin/swarmsight container --drone-id 2 --config config/containers/secure_heartbeat.yaml
#
# Relative paths are relative to the working directory (run from the repo root).
container:
  log_level: info
  leader: "off"
dds:
  domain_id: 0
  transport: udp
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
  security:
    enabled: true
    identity_ca: out/security/ca.cert.pem
    identity_certificate: out/security/drone_{id}/cert.pem
    private_key: out/security/drone_{id}/key.pem
    permissions_ca: out/security/ca.cert.pem
    governance: out/security/governance.p7s
    permissions: out/security/drone_{id}/permissions.p7s
components:
  - component: state_publisher
    params:
      source: hover
      rate_hz: 20
  - component: swarm_monitor
    params:
      dead_after_s: 1.5
