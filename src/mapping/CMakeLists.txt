add_library(dymslam_mapping
  atlas.cc
  local_bundle_adjuster.cc
  local_mapper.cc
  local_mapper_params.cc
  map.cc
  motion_prior_cost.cc
  reprojection_cost.cc
)
target_link_libraries(dymslam_mapping
  PUBLIC dymslam_core dymslam_tracking Eigen3::Eigen
  PRIVATE Ceres::ceres)
