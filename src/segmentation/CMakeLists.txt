add_library(dymslam_segmentation
  multi_model.cc
  geometric_models.cc
  rigid_motion.cc
  segmentation_params.cc
  motion_segmenter.cc
  object_ba.cc
  object_matching.cc
  object_tracker.cc
  object_tracker_pose.cc
  object_tracker_backfill.cc
  object_tracker_continuation.cc
  object_tracker_merge.cc
  object_photometric.cc
  object_surface.cc
)
target_link_libraries(dymslam_segmentation PUBLIC dymslam_core opencv_core Eigen3::Eigen PRIVATE dymslam_mapping dymslam_tracking opencv_calib3d opencv_imgproc)
