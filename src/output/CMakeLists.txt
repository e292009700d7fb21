add_library(dymslam_output run_writer.cc)
target_link_libraries(dymslam_output
  PUBLIC dymslam_core
  PRIVATE dymslam_trajectory nlohmann_json::nlohmann_json)
