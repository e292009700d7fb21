#include "dense_stage.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "dymslam/core/atomic_file.h"
#include "dymslam/dense/labeling.h"
#include "dymslam/dense/boundary_refine.h"
#include "dymslam/dense/motion_check.h"
#include "dymslam/dense/object_model.h"
#include "dymslam/core/ply_io.h"
#include "dymslam/dense/scene_export.h"
#include "dymslam/dense/stereo_depth.h"
#include "dymslam/dense/voxel_map.h"

namespace dymslam {

namespace {
void orThrow(const Status& s) {
  if (!s) throw std::runtime_error(s.message());
}
std::string frameName(std::uint64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06llu", static_cast<unsigned long long>(index));
  return buf;
}
}  // namespace

DenseStage::DenseStage(const StereoRig& rig, const DenseParams& params, DenseStageOptions options,
                       Profiler* profiler)
    : rig_(rig),
      params_(params),
      options_(std::move(options)),
      profiler_(profiler),
      depth_(std::make_unique<StereoDepth>(rig, params)),
      labeler_(std::make_unique<FrameLabeler>(params)),
      static_map_(std::make_unique<StaticVoxelMap>(params)) {
  orThrow(makeDirs(options_.output_dir + "/masks"));
}

DenseStage::~DenseStage() = default;

std::map<int, cv::Mat> DenseStage::projectedMasks(const FrameMsg& msg) const {
  std::map<int, cv::Mat> masks;
  if (!params_.projected_mask_rule || !msg.objects) return masks;
  const SE3 T_cw = msg.frame->T_world_camera.inverse();
  for (const auto& o : msg.objects->objects) {
    auto it = models_.find(o.id);
    if (it == models_.end() || static_cast<int>(it->second->size()) < params_.projected_mask_min_points) continue;
    masks[o.id] = projectModelMask(it->second->cloud().xyz, T_cw * o.T_world_object, rig_, params_.object_voxel_size,
                                   params_.projected_mask_splat, params_.projected_mask_close,
                                   params_.projected_mask_dilate);
  }
  return masks;
}

void DenseStage::process(const FrameMsg& msg) {
  if (msg.skipped || !msg.frame) return;
  const TrackedFrame& f = *msg.frame;
  const bool keyframe = f.is_keyframe && (last_fused_ < 0 || static_cast<long long>(msg.index) - last_fused_ >=
                                                                  options_.keyframe_gap);
  if (keyframe) last_fused_ = static_cast<long long>(msg.index);
  cv::Mat depth;
  if (keyframe) {
    ScopedTimer t(profiler_, "dense.stereo");
    auto d = depth_->compute(msg.left, msg.right);
    if (!d) throw std::runtime_error("dense stereo: " + d.message());
    depth = d->depth;
  }
  if (msg.objects) {  // poses recovered for earlier frames: for the back-fill and the motion check
    for (const auto& o : msg.objects->objects) {
      first_output_.emplace(o.id, msg.index);
      if (o.earlier.empty()) continue;
      if (params_.mask_backfill_frames > 0) backfill_pending_[o.id] = backfill_pending_[o.id] || o.first_sight;
      for (const auto& [idx, T_wo] : o.earlier) {
        auto it = kept_masks_.find(idx);
        if (it != kept_masks_.end()) it->second.T_world_object[o.id] = T_wo;
        for (PastFrame& p : past_)
          if (p.index == idx) p.T_world_object[o.id] = T_wo;
      }
    }
  }
  cv::Mat grey;
  if (params_.motion_check || params_.warp_photo_max_diff > 0) grey = motionCheckImage(msg.left);
  const std::vector<LabelledPoint> points = labelledPoints(f.features);
  Result<FrameLabeler::Output> lab = [&]() -> Result<FrameLabeler::Output> {
    ScopedTimer t(profiler_, keyframe ? "dense.labels_keyframe" : "dense.labels");
    // (off keyframes the superpixels serve the labels only)
    if (!keyframe && !labelsNeedSuperpixels(msg, points)) {
      FrameLabeler::Output out;
      out.labels = cv::Mat(msg.left.size(), CV_32S, cv::Scalar(0));
      return out;
    }
    return labeler_->label(msg.left, depth, points, keyframe ? projectedMasks(msg) : std::map<int, cv::Mat>{});
  }();
  if (!lab) throw std::runtime_error("dense labels: " + lab.message());
  if (keyframe && params_.motion_check) {
    const PastFrame* prev = framesBack(params_.motion_check_gap);
    if (prev && !depth.empty()) {
      ScopedTimer t(profiler_, "dense.motion_check");
      const std::vector<MotionModelWarp> models = motionModels(msg, grey, depth, lab->labels, *prev);
      if (motionCheck(models, grey, depth, lab->superpixels, prev->grey, &lab->sp_labels) > 0)
        lab->labels = labelImage(lab->superpixels, lab->sp_labels);
    }
    if (params_.boundary_refine && !depth.empty()) {
      ScopedTimer tb(profiler_, "dense.boundary_refine");
      refineBoundaries(msg, msg.left, grey, depth, &lab->labels);
    }
  }
  if (params_.motion_check) remember(msg, grey);
  if (keyframe && params_.object_extent_margin_m > 0) cropToObjectExtents(msg, depth, &lab->labels);
  const std::set<int> warped =
      params_.warp_keyframe_masks ? warpKeyframeMasks(msg, keyframe, depth, grey, &lab->labels) : std::set<int>{};
  removeStrayComponents(params_.stray_max_share, params_.stray_min_gap_px, &lab->labels);
  fillObjectHoles(params_.fill_hole_max_share, &lab->labels);
  orThrow(writeMaskPng(options_.output_dir + "/masks/" + frameName(msg.index) + ".png", lab->labels));
  if (params_.mask_backfill_frames > 0) keepMask(msg, lab->labels, warped, grey);
  if (keyframe) fuseKeyframe(msg, depth, lab->labels);
  if (options_.scene_every_frames > 0 && msg.index % options_.scene_every_frames == 0) writeScene(msg);
}

void DenseStage::remember(const FrameMsg& msg, cv::Mat grey) {
  PastFrame p;
  p.index = msg.index;
  p.grey = std::move(grey);
  p.T_world_camera = msg.frame->T_world_camera;
  if (msg.objects)
    for (const auto& o : msg.objects->objects) p.T_world_object[o.id] = o.T_world_object;
  past_.push_back(std::move(p));
  const int keep = std::max(params_.motion_check_gap, params_.boundary_refine ? params_.boundary_max_gap : 0);
  while (static_cast<int>(past_.size()) > keep) past_.pop_front();
}

const DenseStage::PastFrame* DenseStage::framesBack(int n) const {
  if (past_.empty() || n < 1) return nullptr;
  return &past_[static_cast<std::size_t>(std::max(0, static_cast<int>(past_.size()) - n))];
}

std::vector<MotionModelWarp> DenseStage::motionModels(const FrameMsg& msg, const cv::Mat& grey, const cv::Mat& depth,
                                                      const cv::Mat& labels, const PastFrame& prev, int only) const {
  std::vector<MotionModelWarp> models;
  const SE3 T_prev_world = prev.T_world_camera.inverse();
  const SE3& T_wc = msg.frame->T_world_camera;
  models.push_back({0, T_prev_world * T_wc, cv::Rect()});
  if (!msg.objects) return models;
  const cv::Rect image(0, 0, labels.cols, labels.rows);
  const int r = params_.motion_check_region_px;
  for (const auto& o : msg.objects->objects) {
    const auto it = prev.T_world_object.find(o.id);
    if (it == prev.T_world_object.end() || (only >= 0 && o.id != only)) continue;
    const cv::Mat mine = labels == o.id;
    const cv::Rect box = cv::boundingRect(mine);
    if (box.empty()) continue;
    const cv::Rect region = cv::Rect(box.x - r, box.y - r, box.width + 2 * r, box.height + 2 * r) & image;
    SE3 T = T_prev_world * it->second * o.T_world_object.inverse() * T_wc;
    if (params_.motion_check_refine) T = refineMotionPhotometric(grey, depth, prev.grey, rig_, mine, T);
    models.push_back({o.id, T, region});
  }
  return models;
}

int DenseStage::motionCheck(const std::vector<MotionModelWarp>& models, const cv::Mat& grey, const cv::Mat& depth,
                            const Superpixels& sp, const cv::Mat& grey_prev, std::vector<int>* sp_labels) const {
  if (models.size() < 2) return 0;
  MotionCheckOptions opt;
  opt.stride = params_.motion_check_stride;
  opt.truncate = static_cast<float>(params_.motion_check_truncate);
  opt.min_pixels = params_.motion_check_min_pixels;
  opt.ratio = params_.motion_check_ratio;
  opt.min_gain = params_.motion_check_min_gain;
  const auto costs = superpixelWarpCosts(sp, grey, depth, grey_prev, rig_, models, opt);
  return relabelByMotion(sp, costs, models, opt, sp_labels);
}

std::vector<OutlineView> DenseStage::outlineViews(const FrameMsg& msg, const ObjectObservation& o, const cv::Mat& grey,
                                                  const cv::Mat& depth, const cv::Mat& labels) const {
  const cv::Mat mine = labels == o.id;
  const SE3& T_wc = msg.frame->T_world_camera;
  const int last_gap = std::max(params_.motion_check_gap, params_.boundary_max_gap);
  double most_apart = 0;
  const PastFrame* last = nullptr;
  const PastFrame* chosen = nullptr;
  for (int gap = params_.motion_check_gap; gap <= last_gap; ++gap) {
    const PastFrame* p = framesBack(gap);
    if (!p || p == last) break;  // no frame that far back
    last = p;
    const auto it = p->T_world_object.find(o.id);
    if (it == p->T_world_object.end()) break;  // not tracked then
    const SE3 T_prev_world = p->T_world_camera.inverse();
    const SE3 still = T_prev_world * T_wc, moving = T_prev_world * it->second * o.T_world_object.inverse() * T_wc;
    const double apart = meanMotionApart(mine, depth, rig_, still, moving);
    if (apart >= params_.boundary_min_motion_px) {
      chosen = p;
      break;
    }
    if (apart > most_apart) {  // it moved less than that: the frame it moved most since
      most_apart = apart;
      chosen = p;
    }
  }
  if (!chosen) return {};
  const std::vector<MotionModelWarp> models = motionModels(msg, grey, depth, labels, *chosen, o.id);
  if (models.size() != 2) return {};
  return {OutlineView{chosen->grey, models[0].T_prev_cur, models[1].T_prev_cur}};
}

BoundaryRefineOptions DenseStage::boundaryOptions() const {
  BoundaryRefineOptions opt;
  opt.band_px = params_.boundary_band_px;
  opt.patch_radius = params_.boundary_patch_radius;
  opt.truncate = static_cast<float>(params_.motion_check_truncate);
  opt.max_cost = params_.boundary_max_cost;
  opt.min_flow_px = params_.boundary_min_flow_px;
  opt.support_radius = params_.boundary_support_radius;
  opt.sigma_colour = params_.boundary_sigma_colour;
  opt.sigma_inv_depth = params_.boundary_sigma_inv_depth;
  opt.min_evidence = params_.boundary_min_evidence;
  return opt;
}

int DenseStage::refineBoundaries(const FrameMsg& msg, const cv::Mat& bgr, const cv::Mat& grey, const cv::Mat& depth,
                                 cv::Mat* labels) const {
  if (!msg.objects) return 0;
  const BoundaryRefineOptions opt = boundaryOptions();
  int changed = 0;
  for (const auto& o : msg.objects->objects)
    changed += refineOutlineByMotion(bgr, grey, depth, rig_, o.id, outlineViews(msg, o, grey, depth, *labels), opt,
                                     labels);
  return changed;
}

void DenseStage::cropToObjectExtents(const FrameMsg& msg, const cv::Mat& depth, cv::Mat* labels) const {
  if (!msg.objects) return;
  const TrackedFrame& f = *msg.frame;
  for (const auto& o : msg.objects->objects) {
    const SE3 T_oc = o.T_world_object.inverse() * f.T_world_camera;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
    int n = 0;
    for (int i : o.features) {
      const Feature& ft = f.features[static_cast<std::size_t>(i)];
      if (!ft.hasDepth()) continue;
      const Eigen::Vector3d p = T_oc * ft.p_cur;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++n;
    }
    if (n < 10) continue;  // too few to bound it
    if (o.has_extent) {
      lo = lo.cwiseMin(o.extent_min);
      hi = hi.cwiseMax(o.extent_max);
    }
    const Eigen::Vector3d m = Eigen::Vector3d::Constant(params_.object_extent_margin_m);
    cropObjectToBox(depth, o.id, T_oc, rig_, lo - m, hi + m, labels);
  }
}

cv::Mat DenseStage::warpedMask(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object) const {
  return projectModelMask(points_object, T_camera_object, rig_, 0.0, std::max(1, params_.warp_stride / 2), params_.warp_close);
}

cv::Mat DenseStage::warpedMaskBehindStatic(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object,
                                           const std::vector<Eigen::Vector3f>& static_world, const SE3& T_camera_world) const {
  cv::Mat mask = warpedMask(points_object, T_camera_object);
  const cv::Rect box = cv::boundingRect(mask);
  if (params_.warp_occlusion_margin_m <= 0 || box.area() == 0 || static_world.empty()) return mask;
  const int splat = params_.warp_stride / 2;
  removeOccluded(projectDepth(static_world, T_camera_world, rig_, splat, box),
                 projectDepth(points_object, T_camera_object, rig_, splat, box), params_.warp_occlusion_margin_m, &mask);
  return mask;
}

const std::vector<Eigen::Vector3f>* DenseStage::usableKeyframeMask(int id, std::uint64_t index) const {
  const auto it = keyframe_masks_.find(id);
  if (it == keyframe_masks_.end() || it->second.points_object.empty() ||
      index > it->second.index + static_cast<std::uint64_t>(params_.warp_max_age))
    return nullptr;
  return &it->second.points_object;
}

bool DenseStage::labelsNeedSuperpixels(const FrameMsg& msg, const std::vector<LabelledPoint>& points) const {
  std::set<int> voted;
  for (const LabelledPoint& p : points)
    if (p.label > 0) voted.insert(p.label);
  if (voted.empty()) return false;
  if (!params_.warp_keyframe_masks || !msg.objects) return true;
  for (int id : voted) {
    const bool warped = std::any_of(msg.objects->objects.begin(), msg.objects->objects.end(),
                                    [&](const auto& o) { return o.id == id; }) &&
                        usableKeyframeMask(id, msg.index);
    if (!warped) return true;
  }
  return false;
}

std::set<int> DenseStage::warpKeyframeMasks(const FrameMsg& msg, bool keyframe, const cv::Mat& depth,
                                            const cv::Mat& grey, cv::Mat* labels) {
  std::set<int> warped;
  if (!msg.objects) return warped;
  const SE3 T_cw = msg.frame->T_world_camera.inverse();
  const bool occlusion = params_.warp_occlusion_margin_m > 0;
  if (keyframe && occlusion)
    static_points_ = labelPixelsInObjectFrame(*labels, depth, 0, msg.frame->T_world_camera, rig_, params_.warp_stride);
  auto usable = [&](int id) { return usableKeyframeMask(id, msg.index); };
  for (const auto& o : msg.objects->objects) {
    const SE3 T_co = T_cw * o.T_world_object;
    // (a predicted object's region is moved from its last keyframe, as is that of one tracked
    // by its pixels without features; a young one's waits)
    if (keyframe && !o.predicted && !o.features.empty() && !young(o.id, msg.index)) {
      KeyframeMask& km = keyframe_masks_[o.id];
      km.index = msg.index;
      km.points_object = labelPixelsInObjectFrame(*labels, depth, o.id, T_co.inverse(), rig_, params_.warp_stride,
                                                  params_.warp_photo_max_diff > 0 ? grey : cv::Mat(), &km.values);
      if (km.points_object.empty()) continue;  // the back-fill waits for a keyframe with pixels of it
      warped.insert(o.id);
      if (const auto pending = backfill_pending_.find(o.id); pending != backfill_pending_.end()) {
        // (the outline check for a new object's frames before it was found; those of a re-found
        // one are partly interpolated over its gap)
        const bool new_object = pending->second;
        backfill_pending_.erase(pending);
        if (params_.mask_backfill_align) alignEarlierPoses(msg, o, grey, depth, *labels, km.points_object, km.values);
        std::set<std::uint64_t> filled = backfillMasks(o.id, km.points_object, km.values, msg.index, new_object);
        if (params_.mask_backfill_refresh_keyframes > 0 && !filled.empty())
          refresh_[o.id] = {msg.index, params_.mask_backfill_refresh_keyframes, std::move(filled), km.points_object,
                            km.values, static_points_};
      }
      continue;
    }
    const std::vector<Eigen::Vector3f>* all = usable(o.id);
    if (!all) continue;
    // (its keyframe pixels that land on pixels of their grey level here)
    const std::vector<Eigen::Vector3f> own =
        photoConsistentPoints(*all, keyframe_masks_.at(o.id).values, T_co, rig_, grey, params_.warp_photo_max_diff, 1,
                              params_.warp_photo_min_share);
    cv::Mat mask = warpedMask(own, T_co);
    const cv::Rect box = cv::boundingRect(mask);
    if (occlusion && box.area() > 0) {  // that surface and the other objects seen from this frame
      const int splat = params_.warp_stride / 2;
      cv::Mat occluder = projectDepth(static_points_, T_cw, rig_, splat, box);
      for (const auto& other : msg.objects->objects) {
        const std::vector<Eigen::Vector3f>* pts = other.id == o.id ? nullptr : usable(other.id);
        if (!pts) continue;
        const cv::Mat z = projectDepth(*pts, T_cw * other.T_world_object, rig_, splat, box);
        const cv::Mat nearer = (z > 0) & ((occluder <= 0) | (z < occluder));
        z.copyTo(occluder, nearer);
      }
      removeOccluded(occluder, projectDepth(own, T_co, rig_, splat, box),
                     params_.warp_occlusion_margin_m, &mask);
    }
    replaceObjectRegion(mask, o.id, labels);
    warped.insert(o.id);
  }
  return warped;
}

void DenseStage::keepMask(const FrameMsg& msg, const cv::Mat& labels, const std::set<int>& warped,
                          const cv::Mat& grey) {
  KeptMask& k = kept_masks_[msg.index];
  k.labels = labels;
  if (params_.warp_photo_max_diff > 0 && !grey.empty()) grey.convertTo(k.grey, CV_8U);
  k.T_world_camera = msg.frame->T_world_camera;
  k.warped = warped;
  if (msg.objects)
    for (const auto& o : msg.objects->objects) k.T_world_object[o.id] = o.T_world_object;
  if (params_.mask_backfill_outline_frames > 0) {
    k.left = msg.left;
    k.right = msg.right;
    for (auto& [f, old] : kept_masks_)  // the images of the older frames are let go
      if (f + static_cast<std::uint64_t>(params_.mask_backfill_outline_frames) <= msg.index) old.left = old.right = cv::Mat();
  }
  while (static_cast<int>(kept_masks_.size()) > params_.mask_backfill_frames) kept_masks_.erase(kept_masks_.begin());
}

void DenseStage::rewriteMask(std::uint64_t index, cv::Mat* labels) const {
  removeStrayComponents(params_.stray_max_share, params_.stray_min_gap_px, labels);
  fillObjectHoles(params_.fill_hole_max_share, labels);
  orThrow(writeMaskPng(options_.output_dir + "/masks/" + frameName(index) + ".png", *labels));
}

void DenseStage::alignEarlierPoses(const FrameMsg& msg, const ObjectObservation& o, const cv::Mat& grey,
                                   const cv::Mat& depth, const cv::Mat& labels,
                                   const std::vector<Eigen::Vector3f>& points_object, const std::vector<float>& values) {
  if (grey.empty() || depth.empty() || values.size() != points_object.size()) return;
  const cv::Mat mine = labels == o.id;
  if (cv::countNonZero(mine) == 0) return;
  const SE3 T_co_now = msg.frame->T_world_camera.inverse() * o.T_world_object;
  PhotometricRefineOptions opt;
  opt.max_shift_px = params_.mask_backfill_align_max_px;
  for (auto& [f, k] : kept_masks_) {
    if (f >= msg.index || k.warped.count(o.id) || k.grey.empty()) continue;
    const auto it = k.T_world_object.find(o.id);
    if (it == k.T_world_object.end()) continue;
    const SE3 T_cw = k.T_world_camera.inverse();
    const SE3 T_start = T_cw * it->second * T_co_now.inverse();  // this camera -> that camera, moving with o
    cv::Mat then;
    k.grey.convertTo(then, CV_32F);
    const SE3 T = refineMotionPhotometric(grey, depth, then, rig_, mine, T_start, opt);
    // kept only when more of the keyframe pixels land on their own grey level there
    const SE3 T_co_start = T_cw * it->second, T_co = T * T_co_now;
    const double diff = params_.warp_photo_max_diff;
    const std::size_t before = photoConsistentPoints(points_object, values, T_co_start, rig_, k.grey, diff, 1).size();
    const std::size_t after = photoConsistentPoints(points_object, values, T_co, rig_, k.grey, diff, 1).size();
    if (static_cast<double>(after) > static_cast<double>(before) * (1.0 + params_.mask_backfill_align_min_gain))
      it->second = k.T_world_camera * T_co;
  }
}

std::set<std::uint64_t> DenseStage::backfillMasks(int id, const std::vector<Eigen::Vector3f>& points_object,
                                                  const std::vector<float>& values, std::uint64_t index,
                                                  bool check_outline) {
  std::set<std::uint64_t> filled;
  for (auto& [f, k] : kept_masks_) {
    if (f >= index || k.warped.count(id)) continue;
    const auto it = k.T_world_object.find(id);
    if (it == k.T_world_object.end()) continue;
    k.warped.insert(id);
    filled.insert(f);
    const SE3 T_cw = k.T_world_camera.inverse();
    const SE3 T_co = T_cw * it->second;
    const std::vector<Eigen::Vector3f> pts =
        photoConsistentPoints(points_object, values, T_co, rig_, k.grey, params_.warp_photo_max_diff, 1,
                              params_.warp_photo_min_share);
    int changed = replaceObjectRegion(warpedMaskBehindStatic(pts, T_co, static_points_, T_cw), id, &k.labels);
    if (check_outline && params_.mask_backfill_outline_frames > 0) changed += outlineBackfilled(f, id, &k);
    if (changed > 0) rewriteMask(f, &k.labels);
  }
  return filled;
}

int DenseStage::outlineBackfilled(std::uint64_t f, int id, KeptMask* k) {
  if (k->left.empty() || k->right.empty() || k->grey.empty() || cv::countNonZero(k->labels == id) == 0) return 0;
  const auto T_wo = k->T_world_object.find(id);
  if (T_wo == k->T_world_object.end()) return 0;
  // the view: the kept frame motion_check_gap before, else after, with a pose of the object
  const KeptMask* view = nullptr;
  for (const std::int64_t d : {-static_cast<std::int64_t>(params_.motion_check_gap), static_cast<std::int64_t>(params_.motion_check_gap)}) {
    const auto it = kept_masks_.find(static_cast<std::uint64_t>(static_cast<std::int64_t>(f) + d));
    if (it != kept_masks_.end() && !it->second.grey.empty() && it->second.T_world_object.count(id)) {
      view = &it->second;
      break;
    }
  }
  if (!view) return 0;
  ScopedTimer t(profiler_, "dense.backfill_outline");
  // depth around the object's region only (the band the check reaches, with its support window)
  const int reach = params_.boundary_band_px + params_.boundary_support_radius + params_.boundary_patch_radius;
  const cv::Rect box = cv::boundingRect(k->labels == id);
  const cv::Rect region =
      cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach, box.height + 2 * reach) & cv::Rect(0, 0, k->labels.cols, k->labels.rows);
  cv::Mat left8 = k->left, right8 = k->right;
  if (left8.channels() == 3) cv::cvtColor(left8, left8, cv::COLOR_BGR2GRAY);
  if (right8.channels() == 3) cv::cvtColor(right8, right8, cv::COLOR_BGR2GRAY);
  if (left8.type() != CV_8UC1 || right8.type() != CV_8UC1 || left8.size() != right8.size()) return 0;
  const cv::Mat disp = regionDisparity(left8, right8, region, 1.0, params_.num_disparities - 1, params_.block_size);
  cv::Mat depth(k->labels.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < region.height; ++y)
    for (int x = 0; x < region.width; ++x) {
      const float dv = disp.at<float>(y, x);
      if (dv > 0) depth.at<float>(y + region.y, x + region.x) = static_cast<float>(rig_.bf() / dv);
    }
  cv::Mat grey_cur, grey_view;
  k->grey.convertTo(grey_cur, CV_32F);
  view->grey.convertTo(grey_view, CV_32F);
  const SE3 T_view_world = view->T_world_camera.inverse();
  const SE3 still = T_view_world * k->T_world_camera;
  const SE3 moving = T_view_world * view->T_world_object.at(id) * T_wo->second.inverse() * k->T_world_camera;
  return refineOutlineByMotion(k->left, grey_cur, depth, rig_, id, {OutlineView{grey_view, still, moving}},
                               boundaryOptions(), &k->labels);
}

void DenseStage::refreshBackfill() {
  for (auto it = refresh_.begin(); it != refresh_.end();) {
    const int id = it->first;
    const auto km = keyframe_masks_.find(id);
    if (km != keyframe_masks_.end() && km->second.index > it->second.before && !km->second.points_object.empty()) {
      std::vector<Eigen::Vector3f>& all = it->second.points_object;
      std::vector<float>& values = it->second.values;
      const bool with_values = values.size() == all.size() && km->second.values.size() == km->second.points_object.size();
      all.insert(all.end(), km->second.points_object.begin(), km->second.points_object.end());
      if (with_values) values.insert(values.end(), km->second.values.begin(), km->second.values.end());
      else values.clear();
      for (auto& [f, k] : kept_masks_) {
        if (!it->second.frames.count(f)) continue;
        const auto T = k.T_world_object.find(id);
        if (T == k.T_world_object.end()) continue;
        const SE3 T_cw = k.T_world_camera.inverse();
        const SE3 T_co = T_cw * T->second;
        const std::vector<Eigen::Vector3f> pts =
            photoConsistentPoints(all, values, T_co, rig_, k.grey, params_.warp_photo_max_diff, 1,
                              params_.warp_photo_min_share);
        if (replaceObjectRegion(warpedMaskBehindStatic(pts, T_co, it->second.static_world, T_cw), id, &k.labels) > 0)
          rewriteMask(f, &k.labels);
      }
      --it->second.left;
    }
    it = it->second.left <= 0 ? refresh_.erase(it) : std::next(it);
  }
}

bool DenseStage::young(int id, std::uint64_t index) const {
  const auto it = first_output_.find(id);
  return it != first_output_.end() && index < it->second + static_cast<std::uint64_t>(params_.object_min_age_frames);
}

void DenseStage::fuseKeyframe(const FrameMsg& msg, const cv::Mat& depth, const cv::Mat& labels) {
  ScopedTimer t(profiler_, "dense.fusion");
  const SE3& T_wc = msg.frame->T_world_camera;
  static_map_->update(depth, msg.left, labels, T_wc, rig_);
  if (msg.objects) {
    for (const auto& o : msg.objects->objects) {
      // its pixels are its last keyframe's, moved with a prediction; or a young object's
      if (o.predicted || young(o.id, msg.index)) continue;
      auto& model = models_[o.id];
      if (!model) model = std::make_unique<ObjectModel>(o.id, params_);
      model->integrate(depth, msg.left, labels, T_wc, o.T_world_object, rig_);
    }
  }
  refreshBackfill();
  ++keyframes_;
  if (options_.save_every_keyframes > 0 && keyframes_ % options_.save_every_keyframes == 0) saveMaps();
}

void DenseStage::writeScene(const FrameMsg& msg) {
  std::map<int, const ColoredCloud*> clouds;
  std::map<int, SE3> poses;
  if (msg.objects) {
    for (const auto& o : msg.objects->objects) {
      auto it = models_.find(o.id);
      if (it == models_.end()) continue;
      clouds[o.id] = &it->second->cloud();
      poses[o.id] = o.T_world_object;
    }
  }
  orThrow(writeScenePly(options_.output_dir + "/scene/" + frameName(msg.index) + ".ply", static_map_->cloud(),
                        clouds, poses));
}

void DenseStage::saveMaps() {
  ScopedTimer t(profiler_, "dense.save");
  orThrow(writePly(options_.output_dir + "/static_map.ply", static_map_->cloud()));
  for (const auto& [id, model] : models_) {
    if (model->size() == 0) continue;
    orThrow(writePly(options_.output_dir + "/objects/" + std::to_string(id) + "/model.ply", model->cloud()));
  }
}

std::size_t DenseStage::staticMapPoints() const { return static_map_->size(); }

}  // namespace dymslam
