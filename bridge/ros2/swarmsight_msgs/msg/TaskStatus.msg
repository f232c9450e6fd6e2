# Observer -> leader, on /swarm/task_status (reliable, bounded history).
# Generated from idl/swarmsight_msgs/msg/TaskStatus.idl; must stay field-for-field equal (msg_matches_idl_test).
uint8 ACCEPTED=1
uint8 REJECTED=2
uint8 DONE=3
uint8 ABORTED=4
uint8 REASON_NONE=0
uint8 REASON_SAFETY=1
uint8 REASON_VISIBILITY=2
uint8 REASON_BUSY=3
uint8 REASON_STALE=4
uint8 REASON_SUPERSEDED=5
std_msgs/Header header
uint64 task_id
uint32 leader_id
uint64 leader_term
uint32 observer_id
uint32 target_id
uint8 status
uint8 reason
string detail
