# The example component next to swarmsight's own: state_publisher (a hovering
# drone), swarm_monitor (what this drone hears) and beacon (ours, from
# SWARMSIGHT_COMPONENT_PATH).
container:
  log_level: info
  leader: "off"
dds:
  domain_id: 0
  transport: udp
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
components:
  - component: state_publisher
    params: {source: hover, rate_hz: 20}
  - component: swarm_monitor
    params: {expected_drones: [42]}
  - component: beacon
    params: {rate_hz: 10, as_drone: 42}
