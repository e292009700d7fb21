dymslam_add_test(system_test SOURCES system_test.cc offline_cli_test.cc dense_stage_test.cc
  LIBS dymslam_system dymslam_io dymslam_trajectory nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(system_test dymslam_offline dymslam_eval_app)
# (the dense stage is the system's own module: its header is not public)
target_include_directories(system_test PRIVATE ${PROJECT_SOURCE_DIR}/src/system)
