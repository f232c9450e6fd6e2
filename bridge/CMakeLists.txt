# ROS 2 bridge (issue 8)
