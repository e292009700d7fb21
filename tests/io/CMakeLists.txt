dymslam_add_test(io_test
  SOURCES
    kitti_calib_test.cc
    rectifier_test.cc
    zed_conf_test.cc
    euroc_test.cc
    sequence_test.cc
    settings_test.cc
  LIBS dymslam_io opencv_imgcodecs opencv_imgproc opencv_calib3d)
