dymslam_add_test(segmentation_test
  SOURCES multi_model_test.cc motion_segmenter_test.cc object_tracker_test.cc object_reporting_test.cc
          object_persistence_test.cc object_continuation_test.cc
          object_pose_noise_test.cc object_photometric_test.cc object_surface_test.cc
          object_pixel_tracking_test.cc
  LIBS dymslam_segmentation)

# Benchmark (not a test): scripts/benchmark_segmentation.sh runs it.
add_executable(segmentation_bench segmentation_bench.cc)
target_link_libraries(segmentation_bench PRIVATE dymslam_segmentation)

# Real-data measurement (not a test): tracker + segmentation on a dev_* sequence against
# the ground-truth masks and object poses. Usage: segmentation_eval <sequence_dir> [n_frames]
add_executable(segmentation_eval segmentation_eval.cc)
target_link_libraries(segmentation_eval PRIVATE dymslam_segmentation dymslam_tracking opencv_imgcodecs)

# Real-data measurement (not a test): direct alignment of one object against the ground truth,
# input by input. Usage: photometric_eval <sequence_dir> <gt_object_id> [first last] [--gap N]
add_executable(photometric_eval photometric_eval.cc)
target_link_libraries(photometric_eval PRIVATE dymslam_segmentation dymslam_tracking opencv_imgcodecs opencv_imgproc)
