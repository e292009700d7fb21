# Shared by the test and the benchmark: measurement on a dev_* sequence with ground truth.
add_library(dymslam_dense_devmeasure STATIC dev_measure.cc)
target_link_libraries(dymslam_dense_devmeasure PUBLIC dymslam_dense dymslam_eval PRIVATE opencv_features2d opencv_imgcodecs)

dymslam_add_test(dense_test
  SOURCES params_test.cc stereo_depth_test.cc slic_test.cc labeling_test.cc motion_check_test.cc boundary_refine_test.cc map_test.cc dev_sequence_test.cc
          stereo_depth_real_test.cc
  LIBS dymslam_dense dymslam_dense_devmeasure opencv_imgcodecs)

# Benchmark (not a test): scripts/benchmark_dense.sh runs it.
add_executable(dense_benchmark dense_benchmark.cc)
target_link_libraries(dense_benchmark PRIVATE dymslam_dense_devmeasure)
