// Parameters of the dense 4D reconstruction: stereo depth, superpixels, label
// assignment, static background map, object models.
#pragma once

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"

namespace dymslam {

struct DenseParams {
  // --- dense stereo (OpenCV StereoSGBM + own left-right check) ---
  int num_disparities = 96;       // search range [0, num_disparities) px, multiple of 16
  int block_size = 5;             // odd; P1 = 8*cn*b^2, P2 = 32*cn*b^2
  int uniqueness_ratio = 10;      // percent
  int speckle_window = 100;       // connected regions smaller than this (px) are removed (0: off)
  int speckle_range = 1;          // max disparity variation inside a region (px)
  int pre_filter_cap = 31;
  bool three_way = true;          // MODE_SGBM_3WAY (else MODE_SGBM)
  bool lr_check = true;           // left-right consistency
  bool lr_check_full = true;      // right disparities from a second SGBM on the mirrored pair at full
                                  // resolution (twice the cost); false: at half resolution (~1/8 of
                                  // the cost), tolerance lr_max_diff + 1 px
  double lr_max_diff = 1.0;       // px
  double min_depth = 0.3;         // metres; nearer/farther depths are dropped
  double max_depth = 30.0;

  // --- SLIC superpixels with depth ---
  int slic_superpixels = 1200;    // wanted number (grid step S = sqrt(W*H/n)); 800 bled small objects
  int slic_iterations = 10;
  int slic_subsample = 2;         // pixel stride of the assignment during the iterations (1: full)
  double slic_nu = 10.0;          // colour normaliser N_u (Lab, 8-bit scale)
  double slic_nd = 0.04;          // inverse-depth normaliser N_d (1/m)

  // --- label assignment ---
  int label_knn = 3;                     // superpixels without features: vote of k nearest labelled ones
                                         // (larger k lets the static majority swallow small objects)
  bool projected_mask_rule = true;       // object superpixels must lie inside the projected object model
  double projected_mask_min_inside = 0.9;
  int projected_mask_keep_votes = 2;     // superpixels with this many own features of the object keep it (0: none)
  bool projected_mask_fill = true;       // ... and static superpixels inside it at the object's depth join it
  double projected_mask_fill_depth_m = 0.08;  // depth tolerance of that fill (m)
  int projected_mask_min_points = 1000;   // smaller models do not apply the rule
  int projected_mask_splat = 1;          // minimum splat radius (px)
  int projected_mask_close = 7;          // morphological close kernel (px, odd; 1: off)
  int projected_mask_dilate = 5;         // then grown by this many px (silhouette tolerance, lets models grow)
  // Motion check of keyframe labels (motion_check.h): each superpixel is moved into the frame
  // motion_check_gap frames back under the static and every object's motion; a clearly better
  // photometric fit of another model's motion relabels it.
  bool motion_check = true;
  int motion_check_gap = 3;              // frames back
  bool motion_check_refine = true;       // each object's motion first refined by direct image alignment
  int motion_check_stride = 2;           // pixel stride of the samples
  double motion_check_truncate = 30.0;   // per-pixel grey-level difference cap
  int motion_check_min_pixels = 12;      // samples a superpixel needs to be judged
  double motion_check_ratio = 0.7;       // best cost < ratio * own cost ...
  double motion_check_min_gain = 3.0;    // ... and lower by this many grey levels
  int motion_check_region_px = 24;       // an object takes superpixels only this close to its box (px)
  // ... then each pixel near an object's outline is judged by the two motions (static world,
  // object; boundary_refine.h): the log ratio of their patch costs, averaged over the pixels
  // of like colour and depth around it, decides.
  bool boundary_refine = true;
  // Checked against the nearest earlier frame (from motion_check_gap back, boundary_max_gap at
  // most) in which the object had moved boundary_min_motion_px (mean) against the static world.
  int boundary_max_gap = 10;
  double boundary_min_motion_px = 4.0;
  int boundary_band_px = 12;             // pixels this close to the outline (either side)
  int boundary_patch_radius = 2;         // (2r+1)^2 patch
  double boundary_max_cost = 5.0;        // a pixel neither motion explains this well has no say
  double boundary_min_flow_px = 1.0;     // ... nor one the two motions move less than this apart
  int boundary_support_radius = 12;      // the evidence is averaged over this window (px) ...
  double boundary_sigma_colour = 20.0;   // ... weighted by colour likeness (8-bit BGR distance) ...
  double boundary_sigma_inv_depth = 0.05;  // ... and inverse-depth likeness (1/m)
  double boundary_min_evidence = 0.25;   // mean log cost ratio that moves a pixel

  // --- static background map ---
  double voxel_size = 0.025;             // metres
  int fuse_stride = 1;                   // fuse every n-th pixel in x and y
  double fuse_max_depth = 12.0;          // metres
  // Masks of frames between keyframes: each object's pixels of the last fused keyframe (with
  // dense depth) moved by the object's pose change replace its superpixel labels.
  bool warp_keyframe_masks = true;
  int warp_max_age = 10;                 // keyframe masks older than this many frames are not used
  int warp_stride = 2;                   // every n-th keyframe pixel is warped
  int warp_close = 7;                    // the moved pixels' mask closed with this kernel (px, odd): fills the
                                         // gaps of the strided, photo-checked pixels
  // ... and leaves the pixels where the last keyframe's static surface or another object's
  // keyframe pixels, seen from this frame, lie this much in front of it (it moved behind
  // something; 0: off).
  double warp_occlusion_margin_m = 0.3;
  // ... and leaves the keyframe pixels that land more than 1 px from a pixel of this frame within
  // this many grey levels (blurred image) of their own: static pixels taken into the keyframe
  // mask do not move with the object (0: off). Also for the back-filled frames. Not when fewer
  // than warp_photo_min_share of them match (then the object's pose is off).
  double warp_photo_max_diff = 12;
  double warp_photo_min_share = 0.5;
  // An object found (or found again) later than it came into view: its first keyframe mask,
  // moved with its recovered earlier poses, is added to the masks of the frames before (and
  // of those since, not yet warped), which are written again. Masks of this many recent frames
  // are kept for it (0: off).
  int mask_backfill_frames = 80;
  // The back-filled masks are drawn again from the object's fused model at each of this many
  // keyframes after (its first keyframe shows a part of it only; 0: not redrawn; a redraw undoes
  // the outline check below, which gains more on dev_turntable).
  int mask_backfill_refresh_keyframes = 0;
  // The object's recovered poses in those frames are first refined by direct alignment of its
  // keyframe pixels with each frame's image (moving them by at most this many px, mean; off:
  // the object tracker aligns them itself now, and this moved some frames' poses out of line
  // with their neighbours', which the outline check compares them with).
  bool mask_backfill_align = false;
  double mask_backfill_align_max_px = 8.0;
  double mask_backfill_align_min_gain = 0.1;   // ... and lands this much larger a share of them on their grey level
  // A new object's back-filled masks of the last this many frames get the pixel-level outline
  // check (boundary_*) against the kept frame motion_check_gap before or after, with a dense
  // disparity around the object: the model, seen later, may lack the faces seen then (0: off;
  // the input pairs of those frames are kept, about 1 MB each at 672x376).
  int mask_backfill_outline_frames = 45;
  // A keyframe in the first object_min_age_frames frames of an object's output keeps no mask of
  // it (moved to the next frames, back-filled) and adds nothing to its model: its first labels
  // come from the few features of a young object (0: from its first frame).
  int object_min_age_frames = 4;
  double stray_max_share = 0.1;   // pieces of an object's mask below this share of its largest piece ...
  double stray_min_gap_px = 5.0;  // ... and farther than this from it become static (0 share: off)
  double fill_hole_max_share = 0.25;  // static holes in an object's mask up to this share of its area join it (0: off)
  int label_border = 3;                  // static pixels this close (px) to a non-static one are skipped
  double depth_edge_disparity = 1.0;     // skip pixels whose 4-neighbours differ by more (px disparity)
  double carve_margin_disparity = 1.0;   // seen through: map disparity > observed + margin (px)
  int carve_min_votes = 2;               // and at least this many such keyframes (and >= supports)
  int map_min_support = 3;               // exported points: seen consistently in at least this many keyframes

  // --- object models (PCL voxel grid + statistical outlier removal) ---
  double object_voxel_size = 0.01;       // metres
  int object_outlier_k = 16;             // neighbours of the statistical outlier removal (0: off)
  double object_outlier_std = 1.5;       // threshold in standard deviations
  double object_max_depth = 10.0;        // metres
  // Keyframe masks: an object's pixels farther than this outside the box of its points (its
  // labelled features now and its stored points, object frame) become static (0: off).
  double object_extent_margin_m = 0.10;  // 0.05 before the motion check (it now trims the spill)
  int object_label_border = 1;           // object pixels this close to another label are skipped

  // Reads "Dense.<name>" keys present in `node` (root of a settings file); reports every bad
  // value at once. Unknown keys are ignored. Runs check() at the end.
  Status load(const cv::FileNode& node);
  // Checks ranges; names every bad value.
  Status check() const;
};

}  // namespace dymslam
