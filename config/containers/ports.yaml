# Every component with the parameters that switch all of its ports on, for
# listing them (docs/ports.md is generated from this, and the ports test checks
# code, @component blocks and docs against each other):
#   swarmsight container --drone-id 0 --config config/containers/ports.yaml --list-ports --list-format markdown --duration 0
# Run from the repository root (world_sim's scenario path is relative).
container:
  leader: "off"
  status_period_s: 0
  ros_discovery_info: false
dds:
  transport: udp
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
components:
  - component: state_publisher
    params: {source: vio}
  - component: leader_election
  - component: drift_estimator
    params: {publish_associations: true}   # its optional evaluation port too
  - component: localization_corrector
  - component: yaw_planner
  - component: observation_executor
  - component: local_mapper
    params: {input: both}
  - component: drone_detector
    params: {association_prior: states}
  - component: swarm_monitor
  - component: viz_bridge
  - component: px4_bridge
  - component: foxglove_bridge
    params: {port: 0, drones: 1}
  - component: world_sim
    params: {scenario: config/scenarios/test_pair_short.yaml, mode: active, detections: geometric, score_associations: true}
  - component: camera_sim
