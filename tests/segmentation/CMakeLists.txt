dymslam_add_test(segmentation_test
  SOURCES multi_model_test.cc
  LIBS dymslam_segmentation)
