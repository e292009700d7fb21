add_library(dymslam_trajectory
  euroc.cc
  ground_truth.cc
  kitti.cc
  text_util.cc
  trajectory.cc
  tum.cc
)
target_link_libraries(dymslam_trajectory PUBLIC dymslam_core)
