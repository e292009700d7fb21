#include <gtest/gtest.h>

#include <opencv2/core/persistence.hpp>

#include "dymslam/dense/dense_params.h"

namespace dymslam {
namespace {

cv::FileNode parse(cv::FileStorage* fs, const std::string& yaml) {
  fs->open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  return fs->root();
}

TEST(DenseParams, DefaultsPass) { EXPECT_TRUE(DenseParams().check().ok()); }

TEST(DenseParams, LoadsKeys) {
  cv::FileStorage fs;
  DenseParams p;
  ASSERT_TRUE(p.load(parse(&fs, "%YAML:1.0\nDense.num_disparities: 64\nDense.voxel_size: 0.03\nDense.lr_check: 0\nDense.lr_check_full: 0\n")).ok());
  EXPECT_EQ(p.num_disparities, 64);
  EXPECT_DOUBLE_EQ(p.voxel_size, 0.03);
  EXPECT_FALSE(p.lr_check);
  EXPECT_FALSE(p.lr_check_full);
}

TEST(DenseParams, ReportsEveryBadKey) {
  cv::FileStorage fs;
  DenseParams p;
  const Status s = p.load(parse(&fs, "%YAML:1.0\nDense.num_disparities: 50\nDense.block_size: 4\nDense.lr_check: 3\n"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Dense.lr_check"), std::string::npos) << s.message();
  p = DenseParams();
  p.num_disparities = 50;
  p.block_size = 4;
  p.object_extent_margin_m = -0.1;
  p.motion_check_ratio = 1.5;
  p.motion_check_gap = 0;
  p.mask_backfill_frames = -1;
  p.mask_backfill_refresh_keyframes = -1;
  p.mask_backfill_outline_frames = 201;
  p.warp_occlusion_margin_m = -0.1;
  p.boundary_patch_radius = 6;
  p.boundary_support_radius = -1;
  p.boundary_sigma_inv_depth = 0;
  p.stray_max_share = 2;
  p.warp_close = 4;
  p.object_min_age_frames = -1;
  const Status c = p.check();
  EXPECT_NE(c.message().find("Dense.num_disparities"), std::string::npos) << c.message();
  EXPECT_NE(c.message().find("Dense.block_size"), std::string::npos) << c.message();
  EXPECT_NE(c.message().find("Dense.object_extent_margin_m"), std::string::npos) << c.message();
  for (const char* key : {"Dense.motion_check_ratio", "Dense.motion_check_gap", "Dense.mask_backfill_frames", "Dense.mask_backfill_refresh_keyframes",
                          "Dense.mask_backfill_outline_frames",
                          "Dense.warp_occlusion_margin_m", "Dense.boundary_patch_radius", "Dense.boundary_support_radius",
                          "Dense.boundary_sigma_inv_depth", "Dense.stray_max_share", "Dense.warp_close",
                          "Dense.object_min_age_frames"})
    EXPECT_NE(c.message().find(key), std::string::npos) << key << ": " << c.message();
}

}  // namespace
}  // namespace dymslam
