# Dense 4D reconstruction: stereo depth, superpixel labels, static map, object models.
# PCL is used only inside object_model.cc (PRIVATE).
add_library(dymslam_dense
  dense_params.cc
  stereo_depth.cc
  slic.cc
  labeling.cc
  motion_check.cc
  boundary_refine.cc
  fusion_util.cc
  voxel_map.cc
  object_model.cc
  scene_export.cc
)
target_link_libraries(dymslam_dense
  PUBLIC dymslam_core dymslam_tracking opencv_core opencv_imgproc Eigen3::Eigen
  PRIVATE opencv_calib3d opencv_imgcodecs ${PCL_LIBRARIES})
target_include_directories(dymslam_dense PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(dymslam_dense PRIVATE ${PCL_DEFINITIONS})
