# swarm100: 100 drones in a 10 x 10 grid, 2 m apart, with the geometric
# (fast) detection mode: no images are rendered, detections come from the
# simulator's geometry (FoV, range, occlusion, the same noise model).
# For scalability: the filter and planner must keep up in real time.
name: swarm100
description: 100 drones in a 10 x 10 grid 2 m apart, fast (geometric) detections, 1 m/s, 100 m
drones: 100
seed: 1
duration_s: 0            # 0 = until the formation has covered flight.distance
metrics_rate_hz: 5
modes: [vio, passive, active]

formation:
  shape: grid
  spacing: 2.0           # m
  columns: 10

flight:
  speed: 1.0             # m/s
  max_speed: 2.0         # m/s
  max_accel: 1.5         # m/s^2
  max_yaw_rate: 1.0471975511965976   # rad/s = pi/3
  altitude: 1.5          # m
  distance: 100.0        # m
  start_x: -2.0          # m (front row; the grid extends 18 m behind)
  safety_radius: 0.5     # m

forest:
  trees: 120             # the same density as 75 in 100 x 25 m, over a wider corridor
  x_min: 0.0
  length: 100.0
  width: 40.0
  radius_min: 0.15
  radius_max: 0.30
  lane_half_width: 10.5  # m: the grid spans |y| <= 9 m
  lane_trees: 0

vio:
  rate_hz: 100           # the lower end of real VIO rates keeps 100 drones cheap
  drift_rate_sigma: [0.01, 0.01, 0.005]
  drift_rate_correlation_length: 200.0
  random_walk_distance: [0.01, 0.01, 0.005]
  random_walk_time: [0.0, 0.0, 0.0]
  yaw_drift_rate_sigma: 0.0

detection:
  mode: geometric        # fast mode: no rendering
  sigma: 0.2
  range: 3.0
  min_range: 0.3
  fov_horizontal: 1.3962634015954636
  fov_vertical: 1.0471975511965976
  rate_hz: 15
  occlusion: true
