add_library(dymslam_output object_velocity.cc run_writer.cc)
target_link_libraries(dymslam_output
  PUBLIC dymslam_core dymslam_trajectory
  PRIVATE nlohmann_json::nlohmann_json)
