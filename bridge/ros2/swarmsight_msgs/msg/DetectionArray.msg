# All drones seen in one image, on /swarm/detections (reliable, bounded history).
# header.stamp: the IMAGE time (the filter looks up VIO poses at this time); frame_id "drone_<id>/base_link".
# Generated from idl/swarmsight_msgs/msg/DetectionArray.idl; must stay field-for-field equal (msg_matches_idl_test).
std_msgs/Header header
uint32 observer_id
uint64 seq
Detection[] detections
