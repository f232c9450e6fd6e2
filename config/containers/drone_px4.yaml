# The container for a real PX4 drone without ROS (PX4 v1.14+, uXRCE-DDS):
#
#   MicroXRCEAgent udp4 -p 8888          # on the companion computer (PX4: UXRCE_DDS_CFG = Ethernet/UDP)
#   swarmsight container --drone-id <id> --config config/containers/drone_px4.yaml
#
# px4_bridge turns PX4's /fmu/out/vehicle_odometry (NED/FRD, PX4 clock) into the
# VIO odometry every other component reads (~/vio/odometry, ENU/FLU, our clock)
# and merges the observation yaw into the user's own trajectory set-points on
# their way to /fmu/in/trajectory_setpoint, only while PX4 is in offboard mode.
# docs/ros2.md ("A PX4 drone without ROS") has the PX4 parameters, frames and clock.
# Everything else is drone_real.yaml's.
container:
  log_level: info
  leader: election
  can_lead: true
  status_period_s: 1.0
  status_heartbeat_s: 5.0   # news at once, the rest every 5 s (the radio's budget, docs/benchmarks.md)
  ros_discovery_info: true
  ros_discovery_layout: auto
dds:
  domain_id: 0          # = the agent's domain (MicroXRCEAgent uses ROS_DOMAIN_ID / PX4's UXRCE_DDS_DOM_ID)
  transport: udp
  # Replace with the drone's radio address and the other drones' addresses; keep
  # 127.0.0.1 so the agent on this computer is found on loopback.
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
  multicast_discovery: false
remap:
  # The user's planner publishes px4_msgs/TrajectorySetpoint (NED) here instead of
  # /fmu/in/trajectory_setpoint; px4_bridge forwards it (yaw merged when observing).
  "~/px4/trajectory_setpoint": "~/planner/trajectory_setpoint"
  "~/planned_path": "~/planner/path"
  "~/camera/depth/image_raw": "~/stereo/depth/image_raw"
  "~/camera/gray/image_raw": "~/stereo/left/image_rect"
  "~/camera/depth/camera_info": "~/stereo/depth/camera_info"
components:
  - component: px4_bridge             # PX4 <-> swarmsight (frames, clock, set-points, offboard gate)
    params:
      omega: 1.0471975511965976       # = yaw_planner / observation_executor omega [rad/s]
      # PX4 v1.16+: VehicleStatus is message version 1 -> /fmu/out/vehicle_status_v1;
      # PX4 v1.14/v1.15: /fmu/out/vehicle_status (and their VehicleStatus layout, see docs).
      status_topic: /fmu/out/vehicle_status_v1
      offboard_heartbeat: false       # true: hover under swarmsight alone (with hold: true)
  - component: state_publisher        # VIO -> /swarm/states (with PX4's reset count)
    params: {source: vio, rate_hz: 20}
  - component: localization_corrector
  - component: leader_election
  - component: drone_detector
    dedicated_thread: true
    params: {backend: classical}
  - component: local_mapper
    dedicated_thread: true
    params: {input: depth}
  - component: drift_estimator
    dedicated_thread: true
  - component: yaw_planner
  - component: observation_executor   # ~/yaw_command -> px4_bridge
