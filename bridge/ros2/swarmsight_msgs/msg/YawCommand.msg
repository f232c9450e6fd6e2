# Yaw set-point for the flight controller (on-board, /drone_<id>/yaw_command).
# yaw [rad, (-pi, pi]] in the drone's VIO world W; max_yaw_rate [rad/s]; task_id 0 = follow the flight heading.
# Generated from idl/swarmsight_msgs/msg/YawCommand.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 drone_id
float64 yaw
float64 max_yaw_rate
uint64 task_id
