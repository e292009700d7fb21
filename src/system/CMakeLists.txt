add_library(dymslam_system system.cc system_params.cc dense_stage.cc)
target_link_libraries(dymslam_system
  PUBLIC dymslam_core dymslam_pipeline dymslam_output dymslam_tracking dymslam_mapping
         dymslam_segmentation dymslam_dense opencv_core)
