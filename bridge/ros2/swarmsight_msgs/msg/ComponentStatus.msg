# Periodic health of one component, on /swarm/status (best effort): drop counters by reason and a text summary.
# Generated from idl/swarmsight_msgs/msg/ComponentStatus.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 drone_id
string component_name
bool active
string[] counter_names
uint64[] counter_values
string summary
