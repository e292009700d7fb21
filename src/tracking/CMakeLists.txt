add_library(dymslam_tracking
  direct_alignment.cc
  features.cc
  pose_solver.cc
  stereo_matcher.cc
  tracker.cc
  tracker_params.cc
)
target_link_libraries(dymslam_tracking PUBLIC dymslam_core opencv_features2d opencv_calib3d opencv_imgproc opencv_video Eigen3::Eigen)
