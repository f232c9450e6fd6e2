# Full filter state for failover, on /swarm/filter_snapshot (reliable, transient local, ~1 Hz,
# flow-controlled). drift: 3n [m]; covariance_upper: upper triangle of P row by row, 3n(3n+1)/2 [m^2];
# last_time / last_position: per drone, the last propagation (sim/system time [s], VIO position 3 each [m]),
# so a new leader propagates for the time and distance since. counters: filter counters (applied, rejected by reason).
# Generated from idl/swarmsight_msgs/msg/FilterSnapshot.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 leader_id
uint64 leader_term
uint64 seq
uint32[] drone_ids
float64[] drift
float64[] covariance_upper
float64[] last_time
float64[] last_position
uint64[] counters
