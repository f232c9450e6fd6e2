# A yaw command for mutual observation, leader -> observer, on /swarm/observation_tasks
# (reliable, lifespan: a stale task dies on a lossy link).
# desired_yaw [rad, (-pi, pi]] in the observer's VIO world W; turn_time = 2|dpsi|/omega [s]; hold_time [s].
# target_position: where the observer should expect the target, in the observer's W [m].
# partial: the 95% ellipse is wider than the FoV (centred instead). expires: do not start after this time.
# Generated from idl/swarmsight_msgs/msg/ObservationTask.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint64 task_id
uint32 leader_id
uint64 leader_term
uint32 observer_id
uint32 target_id
float64 desired_yaw
float64 turn_time
float64 hold_time
geometry_msgs/Point target_position
bool partial
builtin_interfaces/Time expires
