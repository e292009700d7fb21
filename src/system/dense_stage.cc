#include "dense_stage.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "dymslam/core/atomic_file.h"
#include "dymslam/dense/labeling.h"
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
  const std::vector<LabelledPoint> points = labelledPoints(f.features);
  Result<FrameLabeler::Output> lab = [&] {
    ScopedTimer t(profiler_, keyframe ? "dense.labels_keyframe" : "dense.labels");
    return labeler_->label(msg.left, depth, points, keyframe ? projectedMasks(msg) : std::map<int, cv::Mat>{});
  }();
  if (!lab) throw std::runtime_error("dense labels: " + lab.message());
  if (keyframe && params_.object_extent_margin_m > 0) cropToObjectExtents(msg, depth, &lab->labels);
  if (params_.warp_keyframe_masks) warpKeyframeMasks(msg, keyframe, depth, &lab->labels);
  orThrow(writeMaskPng(options_.output_dir + "/masks/" + frameName(msg.index) + ".png", lab->labels));
  if (keyframe) fuseKeyframe(msg, depth, lab->labels);
  if (options_.scene_every_frames > 0 && msg.index % options_.scene_every_frames == 0) writeScene(msg);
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

void DenseStage::warpKeyframeMasks(const FrameMsg& msg, bool keyframe, const cv::Mat& depth, cv::Mat* labels) {
  if (!msg.objects) return;
  const SE3 T_cw = msg.frame->T_world_camera.inverse();
  for (const auto& o : msg.objects->objects) {
    const SE3 T_co = T_cw * o.T_world_object;
    if (keyframe) {
      KeyframeMask& km = keyframe_masks_[o.id];
      km.index = msg.index;
      km.points_object = labelPixelsInObjectFrame(*labels, depth, o.id, T_co.inverse(), rig_, params_.warp_stride);
      continue;
    }
    const auto it = keyframe_masks_.find(o.id);
    if (it == keyframe_masks_.end() || it->second.points_object.empty() ||
        msg.index > it->second.index + static_cast<std::uint64_t>(params_.warp_max_age))
      continue;
    const cv::Mat mask = projectModelMask(it->second.points_object, T_co, rig_, 0.0, std::max(1, params_.warp_stride / 2), 3);
    replaceObjectRegion(mask, o.id, labels);
  }
}

void DenseStage::fuseKeyframe(const FrameMsg& msg, const cv::Mat& depth, const cv::Mat& labels) {
  ScopedTimer t(profiler_, "dense.fusion");
  const SE3& T_wc = msg.frame->T_world_camera;
  static_map_->update(depth, msg.left, labels, T_wc, rig_);
  if (msg.objects) {
    for (const auto& o : msg.objects->objects) {
      auto& model = models_[o.id];
      if (!model) model = std::make_unique<ObjectModel>(o.id, params_);
      model->integrate(depth, msg.left, labels, T_wc, o.T_world_object, rig_);
    }
  }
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
