# Mutation fuzzing of the readers of users' files (deterministic seeds; a few thousand cases).
dymslam_add_test(fuzz_test SOURCES parser_fuzz_test.cc
  LIBS dymslam_io dymslam_trajectory dymslam_eval dymslam_system dymslam_core opencv_imgcodecs)
