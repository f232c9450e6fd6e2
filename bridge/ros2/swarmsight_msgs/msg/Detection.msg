# One detected drone. target_id: the id if known (association prior), -1 = anonymous.
# position_body: p_BT_B, target T relative to the observer's body B (FLU) [m].
# covariance: row-major 3x3 of position_body [m^2]. confidence in [0, 1].
# box_*: the bounding box in the depth image [px] (0 size when produced from geometry).
# Generated from idl/swarmsight_msgs/msg/Detection.idl; must stay field-for-field equal (msg_matches_idl_test).
int32 target_id
geometry_msgs/Point position_body
float64[9] covariance
float32 confidence
uint32 box_x
uint32 box_y
uint32 box_width
uint32 box_height
