# Foundation demo / bring-up container: shares a hovering state and reports
# what it hears from the rest of the swarm. Used by `swarmsight swarm` (the
# README's first command before the simulator existed) and the multi-process
# integration tests.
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
    params:
      source: hover      # no VIO on the bench: a fixed hovering pose per drone
      rate_hz: 20
  - component: swarm_monitor
    params:
      dead_after_s: 1.5
