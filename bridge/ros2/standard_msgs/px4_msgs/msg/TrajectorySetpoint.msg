# px4_msgs/TrajectorySetpoint (PX4 v1.16, PX4/px4_msgs release/1.16 392e831): fields and constants of idl/px4_msgs/msg/TrajectorySetpoint.idl.
uint32 MESSAGE_VERSION = 0
uint64 timestamp
float32[3] position
float32[3] velocity
float32[3] acceleration
float32[3] jerk
float32 yaw
float32 yawspeed
