# `swarmsight camera-snapshot`: render one simulated camera frame and run the
# drone detector on it (docs/perception.md).
swarmsight_add_command(NAME camera_snapshot SOURCES camera_snapshot_command.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector opencv_imgcodecs opencv_imgproc)
