add_library(dymslam_core
  atomic_file.cc
  lie.cc
  logging.cc
  param_reader.cc
  ply_io.cc
  pose.cc
  profiler.cc
  stereo_rig.cc
  text_excerpt.cc
)
target_include_directories(dymslam_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(dymslam_core PUBLIC Eigen3::Eigen opencv_core Threads::Threads)
