# The ROS 2 message package bridge/ros2/swarmsight_msgs is built by colcon in a
# ROS 2 workspace, not here; this build only checks that every .msg equals its
# idl/swarmsight_msgs IDL field for field.
swarmsight_add_gtest(NAME msg_matches_idl_test SOURCES test/msg_matches_idl_test.cpp)
