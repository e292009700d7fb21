add_library(dymslam_eval
  association.cc
  camera_metrics.cc
  dense_metrics.cc
  evaluate.cc
  evaluate_camera.cc
  evaluate_dense.cc
  evaluate_objects.cc
  feature_label_metrics.cc
  kitti_metrics.cc
  map_metrics.cc
  mask_metrics.cc
  object_association.cc
  object_metrics.cc
  plot.cc
  report_json.cc
  report_table.cc
  run_output.cc
  velocity_metrics.cc
)
target_link_libraries(dymslam_eval
  PUBLIC dymslam_trajectory opencv_core Eigen3::Eigen
  PRIVATE dymslam_io opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
