add_executable(dymslam_live dymslam_live.cc)
target_link_libraries(dymslam_live PRIVATE dymslam_capture dymslam_system dymslam_io dymslam_pipeline
  nlohmann_json::nlohmann_json CLI11::CLI11)
