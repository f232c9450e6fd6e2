# px4_msgs/OffboardControlMode (PX4 v1.16, PX4/px4_msgs release/1.16 392e831): fields and constants of idl/px4_msgs/msg/OffboardControlMode.idl.
uint64 timestamp
bool position
bool velocity
bool acceleration
bool attitude
bool body_rate
bool thrust_and_torque
bool direct_actuator
