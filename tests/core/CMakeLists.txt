dymslam_add_test(core_test SOURCES param_reader_test.cc profiler_test.cc atomic_file_test.cc pose_test.cc lie_test.cc shared_data_test.cc LIBS dymslam_core)
