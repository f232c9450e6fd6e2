# `swarmsight perception dataset | evaluate`: rendered training / test data
# for learned drone detectors and the side-by-side evaluation of the box
# backends on it (docs/perception.md, "Learned detector").
swarmsight_add_command(NAME perception SOURCES perception_command.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector opencv_imgcodecs opencv_imgproc)
