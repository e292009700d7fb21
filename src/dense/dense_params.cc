#include "dymslam/dense/dense_params.h"

#include <cmath>
#include <string>
#include <vector>

#include "dymslam/core/param_reader.h"

namespace dymslam {

Status DenseParams::load(const cv::FileNode& node) {
  ParamReader r(node, "Dense.");
  r.readInt("num_disparities", &num_disparities);
  r.readInt("block_size", &block_size);
  r.readInt("uniqueness_ratio", &uniqueness_ratio);
  r.readInt("speckle_window", &speckle_window);
  r.readInt("speckle_range", &speckle_range);
  r.readInt("pre_filter_cap", &pre_filter_cap);
  r.readBool("three_way", &three_way);
  r.readBool("lr_check", &lr_check);
  r.readBool("lr_check_full", &lr_check_full);
  r.readDouble("lr_max_diff", &lr_max_diff);
  r.readDouble("min_depth", &min_depth);
  r.readDouble("max_depth", &max_depth);
  r.readInt("slic_superpixels", &slic_superpixels);
  r.readInt("slic_iterations", &slic_iterations);
  r.readInt("slic_subsample", &slic_subsample);
  r.readDouble("slic_nu", &slic_nu);
  r.readDouble("slic_nd", &slic_nd);
  r.readInt("label_knn", &label_knn);
  r.readBool("projected_mask_rule", &projected_mask_rule);
  r.readDouble("projected_mask_min_inside", &projected_mask_min_inside);
  r.readInt("projected_mask_keep_votes", &projected_mask_keep_votes);
  r.readBool("projected_mask_fill", &projected_mask_fill);
  r.readDouble("projected_mask_fill_depth_m", &projected_mask_fill_depth_m);
  r.readInt("projected_mask_min_points", &projected_mask_min_points);
  r.readInt("projected_mask_splat", &projected_mask_splat);
  r.readInt("projected_mask_close", &projected_mask_close);
  r.readInt("projected_mask_dilate", &projected_mask_dilate);
  r.readBool("motion_check", &motion_check);
  r.readInt("motion_check_gap", &motion_check_gap);
  r.readBool("motion_check_refine", &motion_check_refine);
  r.readInt("motion_check_stride", &motion_check_stride);
  r.readDouble("motion_check_truncate", &motion_check_truncate);
  r.readInt("motion_check_min_pixels", &motion_check_min_pixels);
  r.readDouble("motion_check_ratio", &motion_check_ratio);
  r.readDouble("motion_check_min_gain", &motion_check_min_gain);
  r.readInt("motion_check_region_px", &motion_check_region_px);
  r.readBool("boundary_refine", &boundary_refine);
  r.readInt("boundary_max_gap", &boundary_max_gap);
  r.readDouble("boundary_min_motion_px", &boundary_min_motion_px);
  r.readInt("boundary_band_px", &boundary_band_px);
  r.readInt("boundary_patch_radius", &boundary_patch_radius);
  r.readDouble("boundary_max_cost", &boundary_max_cost);
  r.readDouble("boundary_min_flow_px", &boundary_min_flow_px);
  r.readInt("boundary_support_radius", &boundary_support_radius);
  r.readDouble("boundary_sigma_colour", &boundary_sigma_colour);
  r.readDouble("boundary_sigma_inv_depth", &boundary_sigma_inv_depth);
  r.readDouble("boundary_min_evidence", &boundary_min_evidence);
  r.readDouble("voxel_size", &voxel_size);
  r.readInt("fuse_stride", &fuse_stride);
  r.readDouble("fuse_max_depth", &fuse_max_depth);
  r.readInt("label_border", &label_border);
  r.readBool("warp_keyframe_masks", &warp_keyframe_masks);
  r.readInt("warp_max_age", &warp_max_age);
  r.readInt("warp_stride", &warp_stride);
  r.readInt("warp_close", &warp_close);
  r.readDouble("warp_occlusion_margin_m", &warp_occlusion_margin_m);
  r.readDouble("warp_photo_max_diff", &warp_photo_max_diff);
  r.readDouble("warp_photo_min_share", &warp_photo_min_share);
  r.readInt("mask_backfill_frames", &mask_backfill_frames);
  r.readInt("mask_backfill_refresh_keyframes", &mask_backfill_refresh_keyframes);
  r.readBool("mask_backfill_align", &mask_backfill_align);
  r.readInt("mask_backfill_outline_frames", &mask_backfill_outline_frames);
  r.readInt("object_min_age_frames", &object_min_age_frames);
  r.readDouble("mask_backfill_align_max_px", &mask_backfill_align_max_px);
  r.readDouble("mask_backfill_align_min_gain", &mask_backfill_align_min_gain);
  r.readDouble("stray_max_share", &stray_max_share);
  r.readDouble("stray_min_gap_px", &stray_min_gap_px);
  r.readDouble("fill_hole_max_share", &fill_hole_max_share);
  r.readDouble("depth_edge_disparity", &depth_edge_disparity);
  r.readDouble("carve_margin_disparity", &carve_margin_disparity);
  r.readInt("carve_min_votes", &carve_min_votes);
  r.readInt("map_min_support", &map_min_support);
  r.readDouble("object_voxel_size", &object_voxel_size);
  r.readInt("object_outlier_k", &object_outlier_k);
  r.readDouble("object_outlier_std", &object_outlier_std);
  r.readDouble("object_max_depth", &object_max_depth);
  r.readInt("object_label_border", &object_label_border);
  r.readDouble("object_extent_margin_m", &object_extent_margin_m);
  if (!r.errors().empty()) return Error{joinMessages("bad dense settings: ", r.errors())};
  return check();
}

Status DenseParams::check() const {
  std::vector<std::string> e;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) e.push_back(what);
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  need(num_disparities >= 16 && num_disparities <= 512 && num_disparities % 16 == 0,
       "Dense.num_disparities must be a multiple of 16 in [16, 512] (got " + std::to_string(num_disparities) + ")");
  need(block_size >= 1 && block_size <= 21 && block_size % 2 == 1, "Dense.block_size must be odd in [1, 21]");
  need(uniqueness_ratio >= 0 && uniqueness_ratio <= 100, "Dense.uniqueness_ratio must be in [0, 100]");
  need(speckle_window >= 0, "Dense.speckle_window must be >= 0");
  need(speckle_range >= 1 && speckle_range <= 64, "Dense.speckle_range must be in [1, 64]");
  need(pre_filter_cap >= 1 && pre_filter_cap <= 63, "Dense.pre_filter_cap must be in [1, 63]");
  need(std::isfinite(lr_max_diff) && lr_max_diff >= 0, "Dense.lr_max_diff must be >= 0");
  need(pos(min_depth), "Dense.min_depth must be > 0");
  need(pos(max_depth) && max_depth > min_depth, "Dense.max_depth must be > min_depth");
  need(slic_superpixels >= 4 && slic_superpixels <= 100000, "Dense.slic_superpixels must be in [4, 100000]");
  need(slic_iterations >= 1 && slic_iterations <= 50, "Dense.slic_iterations must be in [1, 50]");
  need(slic_subsample >= 1 && slic_subsample <= 4, "Dense.slic_subsample must be in [1, 4]");
  need(pos(slic_nu), "Dense.slic_nu must be > 0");
  need(pos(slic_nd), "Dense.slic_nd must be > 0");
  need(label_knn >= 1 && label_knn <= 50, "Dense.label_knn must be in [1, 50]");
  need(std::isfinite(projected_mask_min_inside) && projected_mask_min_inside >= 0 && projected_mask_min_inside <= 1,
       "Dense.projected_mask_min_inside must be in [0, 1]");
  need(projected_mask_keep_votes >= 0, "Dense.projected_mask_keep_votes must be >= 0");
  need(projected_mask_min_points >= 0, "Dense.projected_mask_min_points must be >= 0");
  need(projected_mask_splat >= 0 && projected_mask_splat <= 10, "Dense.projected_mask_splat must be in [0, 10]");
  need(projected_mask_close >= 1 && projected_mask_close <= 51 && projected_mask_close % 2 == 1,
       "Dense.projected_mask_close must be odd in [1, 51]");
  need(projected_mask_dilate >= 0 && projected_mask_dilate <= 50, "Dense.projected_mask_dilate must be in [0, 50]");
  need(motion_check_gap >= 1 && motion_check_gap <= 30, "Dense.motion_check_gap must be in [1, 30]");
  need(motion_check_stride >= 1 && motion_check_stride <= 8, "Dense.motion_check_stride must be in [1, 8]");
  need(pos(motion_check_truncate), "Dense.motion_check_truncate must be > 0");
  need(motion_check_min_pixels >= 1, "Dense.motion_check_min_pixels must be >= 1");
  need(pos(motion_check_ratio) && motion_check_ratio <= 1, "Dense.motion_check_ratio must be in (0, 1]");
  need(std::isfinite(motion_check_min_gain) && motion_check_min_gain >= 0, "Dense.motion_check_min_gain must be >= 0");
  need(motion_check_region_px >= 0 && motion_check_region_px <= 500, "Dense.motion_check_region_px must be in [0, 500]");
  need(boundary_max_gap >= 1 && boundary_max_gap <= 30, "Dense.boundary_max_gap must be in [1, 30]");
  need(std::isfinite(boundary_min_motion_px) && boundary_min_motion_px >= 0, "Dense.boundary_min_motion_px must be >= 0");
  need(boundary_band_px >= 1 && boundary_band_px <= 50, "Dense.boundary_band_px must be in [1, 50]");
  need(boundary_patch_radius >= 0 && boundary_patch_radius <= 5, "Dense.boundary_patch_radius must be in [0, 5]");
  need(pos(boundary_max_cost), "Dense.boundary_max_cost must be > 0");
  need(std::isfinite(boundary_min_flow_px) && boundary_min_flow_px >= 0, "Dense.boundary_min_flow_px must be >= 0");
  need(boundary_support_radius >= 0 && boundary_support_radius <= 20, "Dense.boundary_support_radius must be in [0, 20]");
  need(pos(boundary_sigma_colour), "Dense.boundary_sigma_colour must be > 0");
  need(pos(boundary_sigma_inv_depth), "Dense.boundary_sigma_inv_depth must be > 0");
  need(std::isfinite(boundary_min_evidence) && boundary_min_evidence >= 0, "Dense.boundary_min_evidence must be >= 0");
  need(map_min_support >= 1, "Dense.map_min_support must be >= 1");
  need(pos(voxel_size) && voxel_size <= 1, "Dense.voxel_size must be in (0, 1] m");
  need(fuse_stride >= 1 && fuse_stride <= 16, "Dense.fuse_stride must be in [1, 16]");
  need(pos(fuse_max_depth), "Dense.fuse_max_depth must be > 0");
  need(label_border >= 0 && label_border <= 50, "Dense.label_border must be in [0, 50]");
  need(std::isfinite(projected_mask_fill_depth_m) && projected_mask_fill_depth_m >= 0,
       "Dense.projected_mask_fill_depth_m must be >= 0");
  need(warp_max_age >= 1 && warp_max_age <= 100, "Dense.warp_max_age must be in [1, 100]");
  need(warp_stride >= 1 && warp_stride <= 8, "Dense.warp_stride must be in [1, 8]");
  need(warp_close >= 1 && warp_close <= 31 && warp_close % 2 == 1, "Dense.warp_close must be odd, in [1, 31]");
  need(std::isfinite(warp_occlusion_margin_m) && warp_occlusion_margin_m >= 0,
       "Dense.warp_occlusion_margin_m must be >= 0 (0: off)");
  need(std::isfinite(warp_photo_max_diff) && warp_photo_max_diff >= 0, "Dense.warp_photo_max_diff must be >= 0 (0: off)");
  need(std::isfinite(warp_photo_min_share) && warp_photo_min_share >= 0 && warp_photo_min_share <= 1,
       "Dense.warp_photo_min_share must be in [0, 1]");
  need(mask_backfill_frames >= 0 && mask_backfill_frames <= 200, "Dense.mask_backfill_frames must be in [0, 200]");
  need(mask_backfill_outline_frames >= 0 && mask_backfill_outline_frames <= 200,
       "Dense.mask_backfill_outline_frames must be in [0, 200]");
  need(object_min_age_frames >= 0 && object_min_age_frames <= 100, "Dense.object_min_age_frames must be in [0, 100]");
  need(std::isfinite(fill_hole_max_share) && fill_hole_max_share >= 0 && fill_hole_max_share <= 1,
       "Dense.fill_hole_max_share must be in [0, 1]");
  need(mask_backfill_refresh_keyframes >= 0 && mask_backfill_refresh_keyframes <= 50,
       "Dense.mask_backfill_refresh_keyframes must be in [0, 50]");
  need(std::isfinite(mask_backfill_align_max_px) && mask_backfill_align_max_px >= 0,
       "Dense.mask_backfill_align_max_px must be >= 0");
  need(std::isfinite(mask_backfill_align_min_gain) && mask_backfill_align_min_gain >= 0,
       "Dense.mask_backfill_align_min_gain must be >= 0");
  need(std::isfinite(stray_max_share) && stray_max_share >= 0 && stray_max_share <= 1,
       "Dense.stray_max_share must be in [0, 1]");
  need(std::isfinite(stray_min_gap_px) && stray_min_gap_px >= 0, "Dense.stray_min_gap_px must be >= 0");
  need(pos(depth_edge_disparity), "Dense.depth_edge_disparity must be > 0");
  need(std::isfinite(carve_margin_disparity) && carve_margin_disparity >= 0, "Dense.carve_margin_disparity must be >= 0");
  need(carve_min_votes >= 1, "Dense.carve_min_votes must be >= 1");
  need(pos(object_voxel_size) && object_voxel_size <= 1, "Dense.object_voxel_size must be in (0, 1] m");
  need(object_outlier_k >= 0 && object_outlier_k <= 200, "Dense.object_outlier_k must be in [0, 200]");
  need(pos(object_outlier_std), "Dense.object_outlier_std must be > 0");
  need(pos(object_max_depth), "Dense.object_max_depth must be > 0");
  need(object_label_border >= 0 && object_label_border <= 50, "Dense.object_label_border must be in [0, 50]");
  need(std::isfinite(object_extent_margin_m) && object_extent_margin_m >= 0,
       "Dense.object_extent_margin_m must be >= 0 (0: off)");
  if (!e.empty()) return Error{joinMessages("bad dense settings: ", e)};
  return Status::Ok();
}

}  // namespace dymslam
