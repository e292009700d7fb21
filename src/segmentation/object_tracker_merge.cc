// ObjectTracker: an object about to be reported that is a part of one already in the
// output (the engine found a second motion cluster on it that the votes did not join) is
// merged into it instead. See object_tracker.h.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::infinity();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

ObjectTracker::MotionFit ObjectTracker::motionFit(const ObjectObservation& o, const TrackedFrame& frame,
                                                  const StereoRig& rig, const PoseMap& other) const {
  PoseMap own;
  for (const auto& [j, T] : o.earlier) own[j] = T;
  own[frame.index] = o.T_world_object;
  const SE3 T_cw = frame.T_world_camera.inverse();
  const SE3& T_other_now = other.at(frame.index);
  std::vector<double> r_own, r_other, r_static;
  for (int i : o.features) {
    const Feature& f = frame.features[i];
    const auto th = f.track_id < 0 ? track_history_.end() : track_history_.find(f.track_id);
    if (th == track_history_.end()) continue;
    for (const auto& [j, p_cam] : th->second) {  // oldest first
      if (j + static_cast<std::uint64_t>(params_.duplicate_window_frames) < frame.index || j + 2 > frame.index) continue;
      const auto pb = own.find(j);
      const auto pc = camera_poses_.find(j);
      const auto pa = other.find(j);
      if (pb == own.end() || pc == camera_poses_.end() || pa == other.end()) continue;
      const Eigen::Vector3d p0 = pc->second * p_cam;
      const Eigen::Vector3d p_own = o.T_world_object * (pb->second.inverse() * p0);
      Eigen::Vector3d u_own, u_static, u_other;
      if (!projectStereoUvr(rig, T_cw * p_own, &u_own) || !projectStereoUvr(rig, T_cw * p0, &u_static) ||
          !projectStereoUvr(rig, T_cw * (T_other_now * (pa->second.inverse() * p0)), &u_other))
        break;
      const Eigen::Vector2d uv(f.kp.pt.x, f.kp.pt.y);
      r_own.push_back((u_own.head<2>() - uv).norm());
      r_static.push_back((u_static.head<2>() - uv).norm());
      r_other.push_back((u_other.head<2>() - uv).norm());
      break;
    }
  }
  MotionFit fit;
  fit.n = static_cast<int>(r_own.size());
  fit.own_px = median(r_own);
  fit.static_px = median(r_static);
  fit.other_px = median(r_other);
  return fit;
}

int ObjectTracker::duplicateOf(const ObjectObservation& o, const TrackedFrame& frame, const StereoRig& rig,
                               const ObjectFrameResult& out) const {
  if (params_.duplicate_max_px <= 0) return -1;
  int best = -1;
  double best_px = std::numeric_limits<double>::infinity();
  for (const ObjectObservation& a : out.objects) {
    if (a.predicted || a.id == o.id || a.features.empty()) continue;
    const auto st = std::find_if(objects_.begin(), objects_.end(), [&](const ObjectState& s) { return s.id == a.id; });
    if (st == objects_.end() || !st->reported) continue;
    // near: one of its points within duplicate_radius_m of one of A's in this frame
    double near = std::numeric_limits<double>::infinity();
    for (int i : o.features)
      for (int j : a.features)
        if (frame.features[i].hasDepth() && frame.features[j].hasDepth())
          near = std::min(near, (frame.features[i].p_cur - frame.features[j].p_cur).norm());
    if (near > params_.duplicate_radius_m) continue;
    PoseMap a_pose(st->c_history.begin(), st->c_history.end());
    a_pose[frame.index] = a.T_world_object;
    const MotionFit fit = motionFit(o, frame, rig, a_pose);
    // A's motion explains its points about as well as its own does, and much better than
    // the static world
    if (fit.n < 5 || fit.other_px > std::max(params_.duplicate_max_px, 1.5 * fit.own_px) ||
        fit.other_px > 0.5 * fit.static_px)
      continue;
    if (fit.other_px < best_px) {
      best_px = fit.other_px;
      best = a.id;
    }
  }
  return best;
}

}  // namespace dymslam
