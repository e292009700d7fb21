dymslam_add_test(tracking_test
  SOURCES pose_solver_test.cc stereo_matcher_test.cc tracker_test.cc direct_alignment_test.cc
  LIBS dymslam_tracking opencv_imgcodecs)

# Scratch evaluation over a whole sequence (not a test): tracking_eval <sequence_dir> [n]
add_executable(tracking_eval tracking_eval.cc)
target_link_libraries(tracking_eval PRIVATE dymslam_tracking opencv_imgcodecs)

# Measurement (not a test): sub-pixel disparity of the sparse matcher (and SGBM) against KITTI 2015
# ground truth. Usage: stereo_bias_eval [kitti2015_dir]
add_executable(stereo_bias_eval stereo_bias_eval.cc)
target_link_libraries(stereo_bias_eval PRIVATE dymslam_tracking opencv_imgcodecs opencv_calib3d)
target_compile_definitions(stereo_bias_eval PRIVATE DYMSLAM_SHARED_DATA="${DYMSLAM_SHARED_DATA}")
