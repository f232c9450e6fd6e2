# One drone's shared state on /swarm/states (best effort, keep last, 10-30 Hz, lifespan).
# header.stamp: VIO time of the pose; header.frame_id: "drone_<id>/odom" (the drone's VIO world W).
# pose: raw VIO pose of body B (FLU) in W [m]; velocity: v_WB in W [m/s].
# yaw: current yaw of B in W [rad, (-pi, pi]]; flight_yaw: the heading the flight controller wants when
# not observing [rad]. seq: per-drone counter, to spot drops and reordering.
# vio_reset_count: VIO resets the drone's own estimator reported (PX4's reset_counter through px4_bridge;
# 0 for a VIO without one); a change tells the leader "re-initialise, do not fuse across".
# Generated from idl/swarmsight_msgs/msg/DroneState.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 drone_id
uint64 seq
geometry_msgs/Pose pose
geometry_msgs/Vector3 velocity
float64 yaw
float64 flight_yaw
bool can_lead
uint32 vio_reset_count
