# The drone container of `swarmsight launch` (DIR/<mode>/drone.yaml; one process per
# drone, `--drone-id` gives the id; this copy: line4, mode active, `--domain 0`;
# tests/launch/launch_plan_test.cpp keeps it equal to the generator in
# apps/launch/src/launch_plan.cpp). vio mode loads state_publisher only,
# passive the first four components, active all of them.
container:
  log_level: info
  use_sim_time: true     # follow the simulator's /clock
  leader: election       # leader_election activates drift_estimator and yaw_planner on one drone
  status_period_s: 1     # sim s; world_sim reads drift_estimator's updates_applied from /swarm/status
  status_heartbeat_s: 5  # a status without news goes out every 5 s only (StatusThrottle)
  role: drone
  bind_senders: true     # a drone's swarm outputs count only from its own container (docs/security.md)
dds:
  domain_id: 0           # the launcher sets SWARMSIGHT_DOMAIN_ID
  transport: udp
  interfaces:
    - 127.0.0.1          # loopback only
  initial_peers:
    - 127.0.0.1
components:
  # ~/vio/odometry -> /swarm/states (the drone's VIO pose for the leader's filter)
  - component: state_publisher
    params:
      rate_hz: 20
  # discovery-driven election; the simulator starts the clock only when every
  # drone is up, so a short grace suffices
  - component: leader_election
    params:
      startup_grace_s: 0.20000000000000001
  # leader only: /swarm/states + /swarm/detections -> /swarm/drift (the swarm drift filter)
  - component: drift_estimator
    params:
      vio_position_noise: [0, 0, 0]  # the scenario's vio.position_noise, as simulate tells the filter
      vio_attitude_noise: 0          # the simulated attitude has no white noise
      publish_associations: true   # realistic: its associations -> /swarm/associations, scored by world_sim
  # ~/vio/odometry + /swarm/drift -> ~/odometry (corrected; the simulated flight controller flies on it)
  - component: localization_corrector
    params:
      max_rate_hz: 50
  # leader only: the shared filter -> /swarm/observation_tasks (active yaw planning)
  - component: yaw_planner
    params:
      sensing_range: 3                       # scenario detection.range
      horizontal_fov: 1.3962634015954636     # scenario detection.fov_horizontal
      omega: 1.0471975511965976              # scenario flight.max_yaw_rate
  # ~/obstacles (fidelity realistic: the drone's own camera view, depth_scan; ideal: the
  # simulator's ray fan) + ~/vio/odometry -> known map (OctoMap)
  - component: local_mapper
    params:
      resolution: 0.29999999999999999
      max_range: 5                           # realistic: scenario realism.map_range (ideal: 8, the ray fan's range)
      input: cloud                           # --perception rendered: depth (camera_sim's images)
  # tasks + ~/vio/odometry + ~/planned_path + known map -> ~/yaw_command, /swarm/task_status
  - component: observation_executor
    params:
      omega: 1.0471975511965976              # flight.max_yaw_rate
      a_max: 1.5                             # flight.max_accel
      max_range: 4                           # detection.range + 1 m (as swarmsight simulate)
      forward_view_half_angle: 0.58857217402378748  # fov/2 - atan2(0.25 + 0.3, map_range): its own camera maps (realistic)
