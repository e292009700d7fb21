dymslam_add_test(tracking_test
  SOURCES pose_solver_test.cc stereo_matcher_test.cc tracker_test.cc direct_alignment_test.cc
  LIBS dymslam_tracking opencv_imgcodecs)

# Scratch evaluation over a whole sequence (not a test): tracking_eval <sequence_dir> [n]
add_executable(tracking_eval tracking_eval.cc)
target_link_libraries(tracking_eval PRIVATE dymslam_tracking opencv_imgcodecs)
