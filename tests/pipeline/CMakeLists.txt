dymslam_add_test(pipeline_test
  SOURCES spsc_queue_test.cc pipeline_module_test.cc run_control_test.cc
  LIBS dymslam_pipeline)
