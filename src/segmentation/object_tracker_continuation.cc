// ObjectTracker: continuation of a lost object by a new one that occupies its space (see
// SegmentationParams::continue_*). A camera that drives around an object sees a side whose
// features it never saw: the object's stored points and descriptors do not find it there,
// and its motion clusters start a new object. Two rigid objects cannot fill the same space,
// so a new object whose points lie where a recently lost one is predicted to be is that
// object: it keeps the id, and its model grows by the new side.
#include <algorithm>
#include <cmath>

#include "dymslam/core/lie.h"
#include "dymslam/segmentation/object_matching.h"
#include "dymslam/segmentation/object_tracker.h"

namespace dymslam {
namespace {

// Disparity noise of a feature's stereo match (px, 1 sigma): the sub-pixel SAD refinement is
// good to 0.1-0.2 px on the dev sequences (README, Status); 0.3 covers real images.
constexpr double kSigmaDisparityPx = 0.3;

// M^s for a rigid motion M and a real s (constant twist: a turn about a fixed screw axis).
SE3 motionPower(const SE3& M, double s) { return se3Exp(s * se3Log(M)); }

}  // namespace

int ObjectTracker::continuationOf(const ObjectState& obj, const ObjectObservation& o, const TrackedFrame& frame,
                                  const StereoRig& rig, SE3* X) const {
  if (params_.continue_max_gap_s <= 0) return -1;
  // o's points in the world, and the noise of their depth
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> z;
  for (int i : o.features) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || !f.p_cur.allFinite()) continue;
    pts.push_back(frame.T_world_camera * f.p_cur);
    z.push_back(f.p_cur.z());
  }
  if (static_cast<int>(pts.size()) < params_.min_object_features) return -1;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double zm = z[z.size() / 2];
  const double noise = 2 * rig.depthSigma(zm, kSigmaDisparityPx);  // (2 sigma of a point's depth)
  // obj's own poses (o.earlier: those held back until now, oldest first; then this frame's)
  const auto ownPose = [&](std::uint64_t j) -> const SE3* {
    if (j == frame.index) return &o.T_world_object;
    for (const auto& [idx, T] : o.earlier)
      if (idx == j) return &T;
    return nullptr;
  };
  int best = -1;
  double best_share = -1;
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    const ObjectState& old = objects_[k];
    if (&old == &obj || old.absorbed || !old.reported || old.static_region || old.c_history.empty()) continue;
    if (old.last_seen >= frame.index || frame.timestamp - old.last_seen_time > params_.continue_max_gap_s) continue;
    Eigen::Vector3d lo, hi;
    if (!pointExtent(old.points, &lo, &hi)) continue;
    const auto& [ia, Ta] = old.c_history.back();  // its last pose
    // The frame b where both are compared: old's last frame where obj has a pose of its own
    // there too (obj's poses go back before old was lost: both are known), else obj's first
    // frame, with old's predicted poses there: stopped, and on at the constant twist of its
    // recent poses (it may have stopped or gone on in the gap). Old's space at its pose is
    // its points' extent grown by the depth noise of obj's points: a prediction that is off
    // leaves them outside.
    std::uint64_t b = ia;
    const SE3* T_obj_b = ia >= obj.first_index ? ownPose(ia) : nullptr;
    std::vector<SE3> hyp{Ta};
    if (!T_obj_b) {
      if (ia >= obj.first_index) continue;
      b = obj.first_index;
      T_obj_b = &obj.T_wo_first;
      if (old.c_history.front().first < ia) {
        const auto& [i0, T0] = old.c_history.front();
        const SE3 M = Ta * T0.inverse();  // world motion over ia - i0 frames
        hyp.push_back(SE3(motionPower(M, static_cast<double>(b - ia) / static_cast<double>(ia - i0)) * Ta));
      }
    }
    // obj's points at frame b: o's points moved back by obj's own motion since
    const SE3 back = *T_obj_b * o.T_world_object.inverse();
    for (const SE3& T : hyp) {
      const SE3 to_old = T.inverse() * back;
      int inside = 0;
      for (const Eigen::Vector3d& p : pts) {
        const Eigen::Vector3d q = to_old * p;
        inside += (q.array() >= lo.array() - noise).all() && (q.array() <= hi.array() + noise).all();
      }
      const double share = static_cast<double>(inside) / static_cast<double>(pts.size());
      if (share < params_.continue_min_share) continue;
      // (the prediction that went on is preferred: a turning object's space can hold its
      // points in either pose; across objects the larger share wins)
      if (share >= best_share || best == static_cast<int>(k)) {
        best_share = share;
        best = static_cast<int>(k);
        *X = T.inverse() * *T_obj_b;  // the two agree on where the object was at frame b
      }
    }
  }
  return best;
}

void ObjectTracker::continueAs(ObjectState* old, const SE3& X, ObjectState* obj, ObjectObservation* o) const {
  const SE3 Xi = X.inverse();
  const auto re = [&](SE3* T) { *T = *T * Xi; };  // T_?_obj -> T_?_old
  re(&obj->T_co);
  re(&obj->T_wo);
  re(&obj->T_wo_first);
  for (auto& e : obj->c_history) re(&e.second);
  for (auto& e : obj->T_co_history) re(&e.second);
  for (auto& e : obj->held) re(&e.second);
  for (ObjectWindowFrame& wf : obj->window) wf.T_object_camera = X * wf.T_object_camera;
  for (auto& [key, p] : obj->points) p.p_obj = X * p.p_obj;
  for (const auto& [key, p] : old->points) obj->points.emplace(key, p);  // (its own where both have a track)
  re(&o->T_world_object);
  re(&o->T_camera_object);
  for (auto& e : o->earlier) re(&e.second);
  if (o->has_extent) o->has_extent = pointExtent(obj->points, &o->extent_min, &o->extent_max);
  obj->updateVelocity();  // (of the new origin)
  // the frames between (if any): interpolated when it moved on steadily
  fillGap(old->T_wo, old->last_seen, old->v_world, o->earlier.empty() ? obj->last_seen : o->earlier.front().first,
          o->earlier.empty() ? obj->T_wo : o->earlier.front().second, &o->earlier);
  obj->id = old->id;
  obj->last_output = old->last_output;
  obj->first_seen = std::min(obj->first_seen, old->first_seen);
  o->id = old->id;
  old->absorbed = true;
}

}  // namespace dymslam
