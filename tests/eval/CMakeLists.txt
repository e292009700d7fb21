dymslam_add_test(eval_test
  SOURCES camera_metrics_test.cc object_metrics_test.cc eval_program_test.cc dense_metrics_test.cc feature_label_metrics_test.cc
    eval_dense_program_test.cc velocity_metrics_test.cc
  LIBS dymslam_eval opencv_imgcodecs nlohmann_json::nlohmann_json)
# The end-to-end tests run the program.
add_dependencies(eval_test dymslam_eval_app)
