dymslam_add_test(system_test SOURCES system_test.cc offline_cli_test.cc
  LIBS dymslam_system dymslam_io dymslam_trajectory nlohmann_json::nlohmann_json)
add_dependencies(system_test dymslam_offline dymslam_eval_app)
