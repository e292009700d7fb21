add_library(dymslam_io
  calibration.cc
  rectifier.cc
  text_util.cc
  kitti_calib.cc
  orbslam_settings.cc
  zed_conf.cc
  euroc.cc
  sequence.cc
  kitti_sequence.cc
  euroc_sequence.cc
)
target_link_libraries(dymslam_io
  PUBLIC dymslam_core opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_calib3d)
