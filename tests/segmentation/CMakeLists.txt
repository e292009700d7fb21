dymslam_add_test(segmentation_test
  SOURCES multi_model_test.cc motion_segmenter_test.cc object_tracker_test.cc
  LIBS dymslam_segmentation)
