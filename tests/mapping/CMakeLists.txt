dymslam_add_test(mapping_test
  SOURCES atlas_test.cc bundle_adjuster_test.cc local_mapper_test.cc reprojection_cost_test.cc
  LIBS dymslam_mapping Ceres::ceres)
# reprojection_cost_test.cc checks the library's internal cost functions.
target_include_directories(mapping_test PRIVATE ${PROJECT_SOURCE_DIR}/src/mapping)
