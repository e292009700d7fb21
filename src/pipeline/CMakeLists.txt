add_library(dymslam_pipeline
  pipeline_module.cc
  progress_line.cc
  run_control.cc
  spsc_queue.cc
)
target_include_directories(dymslam_pipeline PUBLIC ${READERWRITERQUEUE_INCLUDE_DIR})
target_link_libraries(dymslam_pipeline PUBLIC dymslam_core Threads::Threads)
