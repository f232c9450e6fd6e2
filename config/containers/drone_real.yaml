# The container to run on a real drone:
#
#   swarmsight container --drone-id <id> --config config/containers/drone_real.yaml
#
# Everything swarmsight needs from the flight stack comes in, and the yaw
# set-point goes out, through `remap:` (ROS 2-style topic remapping applied to
# every component of this container), so no component changes for a new stack.
# docs/ros2.md ("Real VIO in, yaw commands out") has the QoS a stack must offer.
container:
  log_level: info
  leader: election      # leader_election activates filter + planner on exactly one drone
  can_lead: true
  status_period_s: 1.0
  status_heartbeat_s: 5.0   # news at once, the rest every 5 s (the radio's budget, docs/benchmarks.md)
  ros_discovery_info: true   # components show up in `ros2 node list` as /drone_<id>/<name>
  ros_discovery_layout: auto # follow the ROS 2 tools seen (jazzy until one is); or jazzy (= iron) | humble
dds:
  domain_id: 0          # = ROS_DOMAIN_ID of the flight stack and of the ROS 2 tools
  transport: udp
  # Replace with the drone's radio address and the other drones' addresses.
  # Keep 127.0.0.1 in both lists so the on-board ROS 2 stack is found on loopback.
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
  multicast_discovery: false
remap:
  # VIO in: nav_msgs/Odometry of the body (FLU) in the drone's VIO world frame.
  # Our readers are best effort, so they match both reliable and best-effort
  # writers (mavros/odometry/out, a VIO node's ~/odometry, ...).
  "~/vio/odometry": /mavros/odometry/out
  # Yaw out: swarmsight_msgs/YawCommand (yaw [rad] in the VIO world, max rate,
  # task id; task 0 = "back to your own heading"); reliable, keep last 20, lifespan 3 s.
  # The flight stack subscribes here (or a small adapter turns it into its set-point).
  "~/yaw_command": "~/swarmsight/yaw_setpoint"
  # The planned trajectory (nav_msgs/Path, stamps = planned times) the safety check uses.
  "~/planned_path": "~/planner/path"
  # The forward depth camera (sensor_msgs/Image 32FC1 [m] or 16UC1 [mm]) and its intrinsics.
  "~/camera/depth/image_raw": "~/stereo/depth/image_raw"
  "~/camera/gray/image_raw": "~/stereo/left/image_rect"
  "~/camera/depth/camera_info": "~/stereo/depth/camera_info"
  # ~/odometry (the corrected odometry with covariance) keeps its name: tools rely on it.
components:
  - component: state_publisher        # VIO -> /swarm/states at radio rate
    params: {source: vio, rate_hz: 20}
  - component: localization_corrector # VIO - drift -> /drone_<id>/odometry (with covariance)
  - component: leader_election
  - component: drone_detector         # depth + gray -> /swarm/detections
    dedicated_thread: true            # image work must not delay the filter
    params: {backend: classical}
  - component: local_mapper           # known map (OctoMap) from the depth camera
    dedicated_thread: true
    params: {input: depth}
  - component: drift_estimator        # leader only: the swarm-wide drift filter
    dedicated_thread: true
  - component: yaw_planner            # leader only: which pair, which yaw
  - component: observation_executor   # on the observer: safety + visibility, yaw out
