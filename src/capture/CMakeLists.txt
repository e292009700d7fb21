add_library(dymslam_capture
  zed_modes.cc
  v4l2_camera.cc
  v4l2_devices.cc
  capture_thread.cc
  kitti_recorder.cc
)
target_link_libraries(dymslam_capture
  PUBLIC dymslam_core dymslam_io dymslam_pipeline opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs)
