# The fake camera: an LD_PRELOAD shim emulating a UVC ZED (see fake_v4l2/fake_v4l2.cc).
add_library(fake_v4l2 SHARED fake_v4l2/fake_v4l2.cc fake_v4l2/fake_device.cc fake_v4l2/fake_frames.cc)
target_link_libraries(fake_v4l2 PRIVATE opencv_imgcodecs opencv_imgproc opencv_core ${CMAKE_DL_LIBS} Threads::Threads)

dymslam_add_test(capture_test
  SOURCES preload_guard.cc zed_modes_test.cc v4l2_camera_test.cc capture_thread_test.cc live_program_test.cc
  LIBS dymslam_capture dymslam_io dymslam_eval dymslam_trajectory opencv_imgcodecs opencv_imgproc
       nlohmann_json::nlohmann_json)
target_compile_definitions(capture_test PRIVATE FAKE_V4L2_LIB="$<TARGET_FILE:fake_v4l2>")
add_dependencies(capture_test fake_v4l2)
foreach(t dymslam_live dymslam_offline)
  if(TARGET ${t})
    add_dependencies(capture_test ${t})
  endif()
endforeach()
