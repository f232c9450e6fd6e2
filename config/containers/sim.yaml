# The sim container of `swarmsight launch` (what it writes into DIR/<mode>/sim.yaml;
# this copy: line4, mode active, `--domain 0`; tests/launch/launch_plan_test.cpp keeps
# it equal to the generator in apps/launch/src/launch_plan.cpp).
# It runs the world simulator and is the clock of the run: its own clock is the
# system clock and it publishes /clock. See docs/simulation.md, "Multi-process launch".
container:
  node_namespace: /sim  # ROS 2 nodes /sim/world and /sim/world_container (unique in `ros2 node list`)
  node_name: world_container
  log_level: info
  use_sim_time: false   # the simulator IS the clock
  leader: off           # no leader-only components here
  can_lead: false
  status_period_s: 0    # no ComponentStatus from the simulator
  role: sim             # announced in USER_DATA: leader election ignores this participant
  bind_senders: true     # only the drone containers' outputs count for the report (docs/reliability.md)
dds:
  domain_id: 0          # the launcher sets SWARMSIGHT_DOMAIN_ID (one domain per run)
  transport: udp
  interfaces:
    - 127.0.0.1         # loopback only
  initial_peers:
    - 127.0.0.1
components:
  # world_sim (components/sim/world_sim_component.cpp): SimWorld of the
  # scenario stepped at `speed` x wall time; publishes /clock, every drone's
  # VIO odometry, /sim/ground_truth, geometric /swarm/detections and (active)
  # planned paths and obstacle clouds; flies the drones on their corrected
  # odometry and yaw commands; writes the mode's result JSON at the end.
  # World time 0 waits for a pre-flight: the clock runs and the drones hover
  # until /swarm/status shows an operational swarm (leader agreed, filter
  # full, topics matched; `wait_for_swarm`, `start_timeout_s` 60 s of wall
  # time; docs/simulation.md).
  # With --perception rendered one camera_sim per drone is added here.
  - component: world_sim
    dedicated_thread: true
    params:
      scenario: config/scenarios/line4.yaml
      seed: -1            # -1: the scenario's seed (--seed)
      duration_s: 0       # 0: the scenario's (--duration)
      distance: 0         # 0: the scenario's (--distance)
      mode: active        # vio | passive | active
      detections: geometric
      speed: 4            # --speed
      result: out/launch/active/result.json
      progress_period_s: 10
      obstacle_range: 8   # = the drones' local_mapper max_range
      score_associations: true   # realistic: the leader's /swarm/associations against the truth of each frame
    name: world           # the ROS 2 node /sim/world
