dymslam_add_test(dense_test
  SOURCES params_test.cc stereo_depth_test.cc slic_test.cc labeling_test.cc map_test.cc
  LIBS dymslam_dense opencv_imgcodecs)
