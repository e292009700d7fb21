add_library(dymslam_segmentation
  multi_model.cc
  geometric_models.cc
  rigid_motion.cc
)
target_link_libraries(dymslam_segmentation PUBLIC dymslam_core opencv_core Eigen3::Eigen)
