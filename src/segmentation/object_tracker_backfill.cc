// ObjectTracker: poses for the frames before an object was confirmed (or seen again), from
// the recent samples of the feature tracks, and interpolation over short gaps. See
// object_tracker.h.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "dymslam/segmentation/object_photometric.h"
#include "dymslam/segmentation/object_tracker.h"
#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {

void ObjectTracker::fillGap(const SE3& T_wo_last, std::uint64_t last, const Eigen::Vector3d& v_before,
                            std::uint64_t now, const SE3& T_wo_now,
                            std::vector<std::pair<std::uint64_t, SE3>>* earlier) const {
  const std::uint64_t b = earlier->empty() ? now : earlier->front().first;
  const SE3& T_b = earlier->empty() ? T_wo_now : earlier->front().second;
  if (params_.gap_fill_frames <= 0 || b <= last + 1 || b - last - 1 > static_cast<std::uint64_t>(params_.gap_fill_frames))
    return;
  const Eigen::Vector3d v_gap = (T_b.translation() - T_wo_last.translation()) / static_cast<double>(b - last);
  if ((v_gap - v_before).norm() > params_.gap_fill_max_velocity_change_m) return;  // it did not move on steadily
  const Eigen::Quaterniond qa(T_wo_last.linear()), qb(T_b.linear());
  std::vector<std::pair<std::uint64_t, SE3>> fill;
  for (std::uint64_t j = last + 1; j < b; ++j) {
    const double s = static_cast<double>(j - last) / static_cast<double>(b - last);
    SE3 T = SE3::Identity();
    T.linear() = qa.slerp(s, qb).toRotationMatrix();
    T.translation() = (1 - s) * T_wo_last.translation() + s * T_b.translation();
    fill.emplace_back(j, T);
  }
  earlier->insert(earlier->begin(), fill.begin(), fill.end());
}

namespace {

struct Sample {
  long track;
  const Eigen::Vector3d* p;  // camera frame of that frame
};

// Whether p (camera frame) lies within radius_px in the image and depth_m in depth of one of the
// members, given by their (u_l, v, u_r) and depths in the same frame.
bool nearAny(const StereoRig& rig, const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& member_uvr,
             const std::vector<double>& member_z, double radius_px, double depth_m) {
  Eigen::Vector3d uvr;
  if (!projectStereoUvr(rig, p, &uvr)) return false;
  for (std::size_t k = 0; k < member_uvr.size(); ++k)
    if (std::abs(member_z[k] - p.z()) <= depth_m &&
        (member_uvr[k].head<2>() - uvr.head<2>()).squaredNorm() <= radius_px * radius_px)
      return true;
  return false;
}

}  // namespace

// On first sight, or when seen again (back to the frame after it was last seen): the object's
// points (its features in this frame, in its frame) are found in the recent samples of their
// tracks; each earlier frame with enough of them gets the pose that aligns the points to those
// samples (refined by stereo reprojection), back until a frame falls short or does not fit.
// Going back, tracks that end before this frame join the object's points: within
// backfill_grow_radius_px (image) and grow_depth_m of one of its points in that frame, and
// moving with the object up to their latest sample (by grow_margin_px better than with the
// static world), so the poses reach back beyond the life of this frame's tracks.
std::vector<std::pair<std::uint64_t, SE3>> ObjectTracker::earlierPoses(const ObjectState& obj, const TrackedFrame& frame,
                                                                       const std::vector<int>& feats, const StereoRig& rig,
                                                                       std::optional<std::uint64_t> last_seen) const {
  std::vector<std::pair<std::uint64_t, SE3>> out;
  const std::uint64_t reach = std::min<std::uint64_t>(params_.backfill_frames, frame.index);
  if (reach == 0) return out;
  // the track samples of the frames within reach, by frame
  std::map<std::uint64_t, std::vector<Sample>> by_frame;
  for (const auto& [tid, h] : track_history_)
    for (const auto& [idx, p] : h)
      if (idx + reach >= frame.index && idx < frame.index) by_frame[idx].push_back({tid, &p});
  // the object's tracks and their points in its frame (this frame's features first, in order)
  // (the mean of its samples so far moved into the object's frame: one stereo sample is noisy in depth)
  struct Member {
    long track;
    Eigen::Vector3d sum;
    int n;
    Eigen::Vector3d point() const { return sum / n; }
  };
  std::vector<Member> mine;
  std::unordered_map<long, std::size_t> is_mine;
  const SE3 T_oc = obj.T_co.inverse();
  for (int i : feats) {
    const Feature& f = frame.features[i];
    if (f.track_id < 0 || !f.hasDepth() || is_mine.count(f.track_id)) continue;
    is_mine[f.track_id] = mine.size();
    mine.push_back({f.track_id, T_oc * f.p_cur, 1});
  }
  std::map<std::uint64_t, SE3> T_co_at{{frame.index, obj.T_co}};  // camera <- object where known
  SE3 T_next = obj.T_co, T_wo_next = obj.T_wo;
  std::vector<cv::Point2f> next_pts;  // the object's points in the frame after j (image, disparity)
  std::vector<float> next_disp;
  stereoPoints(frame, feats, &next_pts, &next_disp);
  bool by_pixels = false;  // on by its pixels from here back
  const bool pixelsBack = params_.backfill_by_pixels && params_.persist_pixel_age > 0 && params_.photometric_pose &&
                          params_.photometric_backfill;
  for (std::uint64_t back = 1; back <= reach; ++back) {
    const std::uint64_t j = frame.index - back;
    if (last_seen && j <= *last_seen) break;
    const auto cam = camera_poses_.find(j);
    if (cam == camera_poses_.end()) break;
    const std::vector<Sample>& samples = by_frame[j];
    std::vector<const Eigen::Vector3d*> at_j(mine.size(), nullptr);
    for (const Sample& s : samples) {
      const auto m = is_mine.find(s.track);
      if (m != is_mine.end()) at_j[m->second] = s.p;
    }
    std::vector<Eigen::Vector3d> src, obs;  // object points, their (u_l, v, u_r) in frame j
    std::vector<double> obs_z;              // and depths there
    std::vector<std::size_t> src_member;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      Eigen::Vector3d uvr;
      if (!at_j[k] || !projectStereoUvr(rig, *at_j[k], &uvr)) continue;
      src.push_back(mine[k].point());
      src_member.push_back(k);
      obs.push_back(uvr);
      obs_z.push_back(at_j[k]->z());
    }
    const std::size_t min_features = static_cast<std::size_t>(params_.backfill_min_features);
    // Too few of its tracks reach back here (a turning object's break soon): on by its pixels
    // (backfill_by_pixels), as far as they align.
    const auto byPixels = [&]() {
      SE3 T;
      const auto after = T_co_at.find(j + 2);
      const std::optional<SE3> T_co_after =
          after != T_co_at.end() ? std::optional<SE3>(after->second) : std::nullopt;
      if (!pixelsBack || !earlierPoseByPixels(obj, j, T_next, T_co_after, rig, &next_pts, &next_disp, &T)) return false;
      const SE3 T_wo = cam->second * T;
      out.emplace_back(j, T_wo);
      T_co_at[j] = T;
      T_next = T;
      T_wo_next = T_wo;
      return true;
    };
    if (by_pixels || src.size() < min_features) {
      by_pixels = true;
      if (byPixels()) continue;
      break;
    }
    SE3 T = T_next;  // camera j <- object, from the next frame's pose
    const std::vector<std::size_t> fit =
        refineAndFit(rig, src, obs, params_.object_huber_px, params_.object_fit_px, params_.disparity_weight, &T);
    if (fit.size() < min_features || fit.size() < 0.6 * src.size() || !T.matrix().allFinite() ||
        ((cam->second * T).translation() - T_wo_next.translation()).norm() > params_.max_jump_m) {
      by_pixels = true;
      if (byPixels()) continue;
      break;
    }
    if (params_.photometric_pose && params_.photometric_backfill) refineEarlierPhotometric(j, rig, next_pts, next_disp, T_next, &T);
    next_pts.clear();
    next_disp.clear();
    for (std::size_t k : fit) {
      next_pts.emplace_back(static_cast<float>(obs[k].x()), static_cast<float>(obs[k].y()));
      next_disp.push_back(static_cast<float>(obs[k].x() - obs[k].z()));
    }
    const SE3 T_wo = cam->second * T;
    out.emplace_back(j, T_wo);
    T_co_at[j] = T;
    T_next = T;
    T_wo_next = T_wo;
    const SE3 T_wc_j = cam->second, T_oc_j = T.inverse();
    for (std::size_t k : fit) {
      Member& m = mine[src_member[k]];
      m.sum += T_oc_j * *at_j[src_member[k]];
      ++m.n;
    }
    if (params_.backfill_grow_radius_px <= 0) continue;
    for (const Sample& s : samples) {
      if (is_mine.count(s.track)) continue;
      const auto th = track_history_.find(s.track);
      if (th == track_history_.end() || th->second.back().first <= j) continue;
      // its latest sample in a frame whose object and camera poses are known (the samples
      // are of the frames before this one)
      const Eigen::Vector3d* p_k = nullptr;
      SE3 T_co_k, T_wc_k;
      for (auto it = th->second.rbegin(); it != th->second.rend() && it->first > j; ++it) {
        const auto o = T_co_at.find(it->first);
        const auto c = camera_poses_.find(it->first);
        if (o == T_co_at.end() || c == camera_poses_.end()) continue;
        T_co_k = o->second;
        T_wc_k = c->second;
        p_k = &it->second;
        break;
      }
      Eigen::Vector3d obs_k;
      if (!p_k || !projectStereoUvr(rig, *p_k, &obs_k)) continue;
      if (!nearAny(rig, *s.p, obs, obs_z, params_.backfill_grow_radius_px, params_.grow_depth_m)) continue;
      const double r_obj = stereoReprojectionError(rig, T_co_k * T_oc_j, *s.p, obs_k);
      const double r_ego = stereoReprojectionError(rig, T_wc_k.inverse() * T_wc_j, *s.p, obs_k);
      if (r_obj > params_.object_huber_px || r_obj + params_.grow_margin_px > r_ego) continue;
      is_mine[s.track] = mine.size();
      mine.push_back({s.track, T_oc_j * *s.p, 1});
    }
  }
  std::reverse(out.begin(), out.end());
  return out;
}

bool ObjectTracker::earlierPoseByPixels(const ObjectState& obj, std::uint64_t j, const SE3& T_co_next,
                                        const std::optional<SE3>& T_co_after, const StereoRig& rig,
                                        std::vector<cv::Point2f>* pts_next, std::vector<float>* disp_next,
                                        SE3* T_co) const {
  const Images *at_j = imagesAt(j), *at_next = imagesAt(j + 1);
  const auto cam_j = camera_poses_.find(j), cam_next = camera_poses_.find(j + 1);
  if (!at_j || !at_next || at_next->right.empty() || cam_j == camera_poses_.end() || cam_next == camera_poses_.end())
    return false;
  // its pixels in frame j + 1: those of the step after (its features there, carried back with
  // its motion) and its stored points placed there
  std::vector<cv::Point2f> region = *pts_next;
  std::vector<float> region_disp = *disp_next;
  seedPoints(pointSeeds(obj, T_co_next, obj.last_seen, rig), rig.bf(), &region, &region_disp);
  if (static_cast<int>(region.size()) < params_.persist_min_features) return false;
  const SE3 T_static = cam_j->second.inverse() * cam_next->second;  // frame j+1 -> frame j, static world
  // starts: on (backwards) at its motion between j + 2 and j + 1 where known, and at rest
  SE3 T_start = T_static;
  std::vector<SE3> starts;
  const auto cam_after = camera_poses_.find(j + 2);
  if (T_co_after && cam_after != camera_poses_.end()) {
    const SE3 W = (cam_next->second * T_co_next) * (cam_after->second * *T_co_after).inverse();  // world, j+2 -> j+1
    const SE3 T_co_j = cam_j->second.inverse() * W.inverse() * cam_next->second * T_co_next;
    T_start = T_co_j * T_co_next.inverse();
    starts.push_back(T_static);
  }
  const ObjectAlignResult r = alignObjectPhotometric(at_j->left, at_next->left, at_next->right, rig, region, region_disp,
                                                     T_static, T_start, ObjectAlignOptions{}, {}, starts);
  if (!alignmentHoldsObject(r)) return false;
  const SE3 T = r.T_prev_cur * T_co_next;
  if (!T.matrix().allFinite() || T.translation().z() <= 0 ||
      ((cam_j->second * T).translation() - (cam_next->second * T_co_next).translation()).norm() > params_.max_jump_m)
    return false;
  *T_co = T;
  // the step after's pixels carried into frame j with the motion found, for the step before
  std::vector<cv::Point2f> pts;
  std::vector<float> disp;
  for (std::size_t k = 0; k < pts_next->size(); ++k) {
    const double d = (*disp_next)[k];
    if (!(d > 0)) continue;
    const double z = rig.bf() / d;
    const Eigen::Vector3d p(((*pts_next)[k].x - rig.cx) * z / rig.fx, ((*pts_next)[k].y - rig.cy) * z / rig.fy, z);
    Eigen::Vector3d uvr;
    if (!projectStereoUvr(rig, r.T_prev_cur * p, &uvr) || uvr.x() < 0 || uvr.y() < 0 || uvr.x() > rig.width - 1 ||
        uvr.y() > rig.height - 1)
      continue;
    pts.emplace_back(static_cast<float>(uvr.x()), static_cast<float>(uvr.y()));
    disp.push_back(static_cast<float>(uvr.x() - uvr.z()));
  }
  *pts_next = std::move(pts);
  *disp_next = std::move(disp);
  return true;
}

void ObjectTracker::refineEarlierPhotometric(std::uint64_t j, const StereoRig& rig, const std::vector<cv::Point2f>& pts_next,
                                             const std::vector<float>& disp_next, const SE3& T_co_next, SE3* T_co) const {
  const Images *at_j = imagesAt(j), *at_next = imagesAt(j + 1);
  const auto cam_j = camera_poses_.find(j), cam_next = camera_poses_.find(j + 1);
  if (!at_j || !at_next || at_next->right.empty() || cam_j == camera_poses_.end() || cam_next == camera_poses_.end() ||
      pts_next.size() < 5)
    return;
  const SE3 T_static = cam_j->second.inverse() * cam_next->second;
  const ObjectAlignResult r = alignObjectPhotometric(at_j->left, at_next->left, at_next->right, rig, pts_next, disp_next,
                                                     T_static, *T_co * T_co_next.inverse());
  if (!r.ok) return;
  const SE3 T = r.T_prev_cur * T_co_next;
  if ((T.translation() - T_co->translation()).norm() <= params_.max_jump_m) *T_co = T;
}

}  // namespace dymslam
