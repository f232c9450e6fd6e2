# line4: the paper's indoor/outdoor case and the default scenario.
# 4 drones abreast (a line across the corridor) 2 m apart at 1 m/s through a
# ~100 m forest corridor. The spacing sits well inside the 3 m detection range:
# with 3 m spacing and a 3 m range every error that pushes a pair apart makes
# the pair unobservable (see line4_wide).
name: line4
description: 4 drones in a line 2 m apart, 1 m/s, 100 m forest corridor
drones: 4
seed: 1
duration_s: 0            # 0 = until the formation has covered flight.distance
metrics_rate_hz: 10
modes: [vio, passive, active]

formation:
  shape: line
  spacing: 2.0           # m

flight:
  speed: 1.0             # m/s
  max_speed: 2.0         # m/s
  max_accel: 1.5         # m/s^2
  max_yaw_rate: 1.0471975511965976   # rad/s = pi/3 (paper)
  altitude: 1.5          # m
  distance: 100.0        # m
  start_x: -2.0          # m (the forest starts at x = 0)
  safety_radius: 0.5     # m

forest:
  trees: 75              # authors: ~75 trees in 100 x 25 m
  x_min: 0.0
  length: 100.0
  width: 25.0
  radius_min: 0.15
  radius_max: 0.30
  lane_half_width: 4.5   # m: the formation spans |y| <= 3 m; the lane keeps trunks 1.5 m away
  lane_trees: 0

vio:
  rate_hz: 200
  drift_rate_sigma: [0.01, 0.01, 0.005]       # m/m: ~1% of distance in xy, 0.5% in z
  drift_rate_correlation_length: 200.0        # m
  random_walk_distance: [0.01, 0.01, 0.005]   # m/sqrt(m)
  random_walk_time: [0.0, 0.0, 0.0]           # m/sqrt(s)
  yaw_drift_rate_sigma: 0.0                   # rad/m (the filter estimates position drift only)

detection:
  mode: geometric
  sigma: 0.2             # m per axis
  range: 3.0             # m
  min_range: 0.3         # m
  fov_horizontal: 1.3962634015954636   # rad = 80 deg
  fov_vertical: 1.0471975511965976     # rad = 60 deg
  rate_hz: 15
  occlusion: true
