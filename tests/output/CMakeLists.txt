dymslam_add_test(output_test SOURCES run_writer_test.cc object_velocity_test.cc
  LIBS dymslam_output nlohmann_json::nlohmann_json)
