# Drift of one drone: d = p_vio - p_true in its W [m]; covariance row-major 3x3 [m^2].
# Corrected position = p_vio - drift.
# Generated from idl/swarmsight_msgs/msg/DroneDrift.idl; must stay field-for-field equal (msg_matches_idl_test).
uint32 drone_id
geometry_msgs/Vector3 drift
float64[9] covariance
