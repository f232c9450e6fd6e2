# Announced by the active leader on /swarm/leader (reliable, transient local, keep last 1):
# its id, its term (only grows) and the live members it sees.
# Generated from idl/swarmsight_msgs/msg/LeaderState.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 leader_id
uint64 term
uint32[] members
