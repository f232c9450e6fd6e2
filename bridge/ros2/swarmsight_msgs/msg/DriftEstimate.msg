# The leader's current estimate for every drone, on /swarm/drift (reliable, transient local, keep last 1).
# Generated from idl/swarmsight_msgs/msg/DriftEstimate.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 leader_id
uint64 leader_term
uint64 seq
DroneDrift[] drifts
