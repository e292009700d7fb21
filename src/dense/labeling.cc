#include "dymslam/dense/labeling.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include <opencv2/imgproc.hpp>

#include "dymslam/tracking/types.h"

namespace dymslam {

std::vector<LabelledPoint> labelledPoints(const std::vector<Feature>& features) {
  std::vector<LabelledPoint> out;
  out.reserve(features.size());
  for (const Feature& f : features) out.push_back({f.kp.pt, f.label});
  return out;
}

namespace {

// Majority of (label -> votes); ties go to static, else to the smaller id.
int majority(const std::map<int, int>& votes) {
  int best = 0, best_n = -1;
  for (const auto& [label, n] : votes) {
    if (n > best_n || (n == best_n && label == 0)) {
      best = label;
      best_n = n;
    }
  }
  return best;
}

}  // namespace

std::vector<int> voteSuperpixelLabels(const Superpixels& sp, const std::vector<LabelledPoint>& points, int knn,
                                      std::vector<int>* own_votes) {
  const int M = sp.size();
  std::vector<std::map<int, int>> votes(M);
  const int W = sp.labels.cols, H = sp.labels.rows;
  for (const LabelledPoint& p : points) {
    if (p.label < 0) continue;
    const int x = static_cast<int>(std::lround(p.uv.x)), y = static_cast<int>(std::lround(p.uv.y));
    if (x < 0 || x >= W || y < 0 || y >= H) continue;
    ++votes[sp.labels.at<int>(y, x)][p.label];
  }
  std::vector<int> labels(M, 0);
  std::vector<int> voted;
  if (own_votes) own_votes->assign(M, 0);
  for (int s = 0; s < M; ++s) {
    if (votes[s].empty()) continue;
    labels[s] = majority(votes[s]);
    if (own_votes) (*own_votes)[s] = votes[s][labels[s]];
    voted.push_back(s);
  }
  if (voted.empty() || knn < 1) return labels;
  std::vector<std::pair<double, int>> dist(voted.size());
  for (int s = 0; s < M; ++s) {
    if (!votes[s].empty()) continue;
    for (std::size_t j = 0; j < voted.size(); ++j) dist[j] = {sp.distance(s, voted[j]), voted[j]};
    const std::size_t k = std::min<std::size_t>(knn, dist.size());
    std::partial_sort(dist.begin(), dist.begin() + k, dist.end());
    std::map<int, int> nv;
    for (std::size_t j = 0; j < k; ++j) ++nv[labels[dist[j].second]];
    int best_n = 0;
    for (const auto& kv : nv) best_n = std::max(best_n, kv.second);
    // Ties: the label of the nearest neighbour among the tied labels.
    for (std::size_t j = 0; j < k; ++j)
      if (nv[labels[dist[j].second]] == best_n) {
        labels[s] = labels[dist[j].second];
        break;
      }
  }
  return labels;
}

cv::Mat projectModelMask(const std::vector<Eigen::Vector3f>& points_object, const SE3& T_camera_object,
                         const StereoRig& rig, double voxel_size, int min_splat, int close_kernel, int dilate) {
  cv::Mat mask(rig.height, rig.width, CV_8U, cv::Scalar(0));
  const Eigen::Matrix3f R = T_camera_object.linear().cast<float>();
  const Eigen::Vector3f t = T_camera_object.translation().cast<float>();
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy;
  for (const Eigen::Vector3f& po : points_object) {
    const Eigen::Vector3f p = R * po + t;
    if (p.z() < 0.05f) continue;
    const float u = fx * p.x() / p.z() + cx, v = fy * p.y() / p.z() + cy;
    const int r = std::max(min_splat, static_cast<int>(std::ceil(0.5 * voxel_size * fx / p.z())));
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    if (iu < -r || iu >= rig.width + r || iv < -r || iv >= rig.height + r) continue;
    for (int y = std::max(0, iv - r); y <= std::min(rig.height - 1, iv + r); ++y) {
      std::uint8_t* row = mask.ptr<std::uint8_t>(y);
      for (int x = std::max(0, iu - r); x <= std::min(rig.width - 1, iu + r); ++x) row[x] = 255;
    }
  }
  if (close_kernel > 1) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(close_kernel, close_kernel));
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  }
  if (dilate > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * dilate + 1, 2 * dilate + 1));
    cv::dilate(mask, mask, k);
  }
  return mask;
}

cv::Mat projectDepth(const std::vector<Eigen::Vector3f>& points, const SE3& T_camera_points, const StereoRig& rig,
                     int splat, cv::Rect roi) {
  cv::Mat z(rig.height, rig.width, CV_32F, cv::Scalar(0));
  roi = roi.area() > 0 ? roi & cv::Rect(0, 0, rig.width, rig.height) : cv::Rect(0, 0, rig.width, rig.height);
  if (roi.area() <= 0) return z;
  const Eigen::Matrix3f R = T_camera_points.linear().cast<float>();
  const Eigen::Vector3f t = T_camera_points.translation().cast<float>();
  const float fx = rig.fx, fy = rig.fy, cx = rig.cx, cy = rig.cy;
  for (const Eigen::Vector3f& q : points) {
    const Eigen::Vector3f p = R * q + t;
    if (p.z() < 0.05f) continue;
    const int iu = static_cast<int>(std::lround(fx * p.x() / p.z() + cx));
    const int iv = static_cast<int>(std::lround(fy * p.y() / p.z() + cy));
    if (iu < roi.x - splat || iu >= roi.x + roi.width + splat || iv < roi.y - splat || iv >= roi.y + roi.height + splat)
      continue;
    for (int y = std::max(roi.y, iv - splat); y <= std::min(roi.y + roi.height - 1, iv + splat); ++y) {
      float* row = z.ptr<float>(y);
      for (int x = std::max(roi.x, iu - splat); x <= std::min(roi.x + roi.width - 1, iu + splat); ++x)
        if (!(row[x] > 0) || p.z() < row[x]) row[x] = p.z();
    }
  }
  return z;
}

int removeOccluded(const cv::Mat& occluder, const cv::Mat& object, double margin, cv::Mat* mask) {
  if (occluder.empty() || occluder.size() != mask->size() || object.size() != mask->size()) return 0;
  std::vector<float> zs;
  for (int y = 0; y < mask->rows; ++y) {
    const std::uint8_t* m = mask->ptr<std::uint8_t>(y);
    const float* o = object.ptr<float>(y);
    for (int x = 0; x < mask->cols; ++x)
      if (m[x] && o[x] > 0) zs.push_back(o[x]);
  }
  if (zs.empty()) return 0;
  std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
  const float median = zs[zs.size() / 2], mg = static_cast<float>(margin);
  int removed = 0;
  for (int y = 0; y < mask->rows; ++y) {
    std::uint8_t* m = mask->ptr<std::uint8_t>(y);
    const float* o = object.ptr<float>(y);
    const float* c = occluder.ptr<float>(y);
    for (int x = 0; x < mask->cols; ++x) {
      if (!m[x] || !(c[x] > 0)) continue;
      const float zo = o[x] > 0 ? o[x] : median;
      if (c[x] < zo - mg) {
        m[x] = 0;
        ++removed;
      }
    }
  }
  return removed;
}

std::vector<Eigen::Vector3f> labelPixelsInObjectFrame(const cv::Mat& labels, const cv::Mat& depth, int label,
                                                      const SE3& T_object_camera, const StereoRig& rig, int stride,
                                                      const cv::Mat& grey, std::vector<float>* values) {
  std::vector<Eigen::Vector3f> out;
  if (values) values->clear();
  if (labels.empty() || depth.empty() || labels.size() != depth.size() || stride < 1) return out;
  const bool with_values = values && grey.type() == CV_32F && grey.size() == labels.size();
  const Eigen::Matrix3f R = T_object_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_object_camera.translation().cast<float>();
  for (int y = 0; y < labels.rows; y += stride) {
    const int* l = labels.ptr<int>(y);
    const float* d = depth.ptr<float>(y);
    for (int x = 0; x < labels.cols; x += stride) {
      if (l[x] != label || !(d[x] > 0)) continue;
      const Eigen::Vector3f pc((x - static_cast<float>(rig.cx)) * d[x] / static_cast<float>(rig.fx),
                               (y - static_cast<float>(rig.cy)) * d[x] / static_cast<float>(rig.fy), d[x]);
      out.push_back(R * pc + t);
      if (with_values) values->push_back(grey.ptr<float>(y)[x]);
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> photoConsistentPoints(const std::vector<Eigen::Vector3f>& points_object,
                                                   const std::vector<float>& values, const SE3& T_camera_object,
                                                   const StereoRig& rig, const cv::Mat& grey, double max_diff,
                                                   int search_px, double min_share) {
  if (max_diff <= 0 || values.size() != points_object.size() || grey.empty() ||
      (grey.type() != CV_32F && grey.type() != CV_8U))
    return points_object;
  const Eigen::Matrix3f R = T_camera_object.linear().cast<float>();
  const Eigen::Vector3f t = T_camera_object.translation().cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(points_object.size());
  for (std::size_t i = 0; i < points_object.size(); ++i) {
    const Eigen::Vector3f p = R * points_object[i] + t;
    bool keep = true;
    if (p.z() > 0) {
      const int x = static_cast<int>(std::lround(rig.fx * p.x() / p.z() + rig.cx));
      const int y = static_cast<int>(std::lround(rig.fy * p.y() / p.z() + rig.cy));
      if (x >= 0 && y >= 0 && x < grey.cols && y < grey.rows) {
        // the closest grey level within `search_px` (the pose is good to about a pixel)
        float best = std::numeric_limits<float>::infinity();
        for (int yy = std::max(0, y - search_px); yy <= std::min(grey.rows - 1, y + search_px); ++yy)
          for (int xx = std::max(0, x - search_px); xx <= std::min(grey.cols - 1, x + search_px); ++xx) {
            const float g = grey.type() == CV_32F ? grey.ptr<float>(yy)[xx] : static_cast<float>(grey.ptr<std::uint8_t>(yy)[xx]);
            best = std::min(best, std::abs(g - values[i]));
          }
        keep = best <= max_diff;
      }
    }
    if (keep) out.push_back(points_object[i]);
  }
  // most of them do not match: the pose is off (not a few static pixels); the test is not made
  if (static_cast<double>(out.size()) < min_share * static_cast<double>(points_object.size())) return points_object;
  return out;
}

int cropObjectToBox(const cv::Mat& depth, int label, const SE3& T_object_camera, const StereoRig& rig,
                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, cv::Mat* labels) {
  if (depth.empty() || depth.type() != CV_32F || depth.size() != labels->size() || labels->type() != CV_32S) return 0;
  const Eigen::Matrix3d R = T_object_camera.linear();
  const Eigen::Vector3d t = T_object_camera.translation();
  int changed = 0;
  for (int y = 0; y < labels->rows; ++y) {
    int* l = labels->ptr<int>(y);
    const float* z = depth.ptr<float>(y);
    for (int x = 0; x < labels->cols; ++x) {
      if (l[x] != label || !(z[x] > 0)) continue;
      const Eigen::Vector3d p =
          R * Eigen::Vector3d((x - rig.cx) * z[x] / rig.fx, (y - rig.cy) * z[x] / rig.fy, z[x]) + t;
      if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) {
        l[x] = 0;
        ++changed;
      }
    }
  }
  return changed;
}

int replaceObjectRegion(const cv::Mat& mask, int label, cv::Mat* labels) {
  if (mask.size() != labels->size()) return 0;
  int changed = 0;
  for (int y = 0; y < labels->rows; ++y) {
    int* l = labels->ptr<int>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels->cols; ++x) {
      if (l[x] == label && !m[x]) {
        l[x] = 0;
        ++changed;
      } else if (l[x] == 0 && m[x]) {
        l[x] = label;
        ++changed;
      }
    }
  }
  return changed;
}

namespace {

// The object ids (> 0) in a label image (CV_32S).
std::set<int> objectIds(const cv::Mat& labels) {
  std::set<int> ids;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] > 0) ids.insert(l[x]);
  }
  return ids;
}

}  // namespace

int fillObjectHoles(double max_share, cv::Mat* labels) {
  if (labels->empty() || max_share <= 0) return 0;
  int changed = 0;
  for (int id : objectIds(*labels)) {
    const cv::Mat mine = *labels == id;
    const cv::Rect box = cv::boundingRect(mine);
    if (box.width < 3 || box.height < 3) continue;
    const cv::Mat other = ~mine(box);
    cv::Mat comp, stats, centroids;
    const int n = cv::connectedComponentsWithStats(other, comp, stats, centroids, 4, CV_32S);
    const double limit = max_share * cv::countNonZero(mine(box));
    for (int c = 1; c < n; ++c) {
      const int x = stats.at<int>(c, cv::CC_STAT_LEFT), y = stats.at<int>(c, cv::CC_STAT_TOP);
      const int w = stats.at<int>(c, cv::CC_STAT_WIDTH), h = stats.at<int>(c, cv::CC_STAT_HEIGHT);
      if (x == 0 || y == 0 || x + w == box.width || y + h == box.height) continue;  // open to the outside
      if (stats.at<int>(c, cv::CC_STAT_AREA) > limit) continue;
      for (int yy = y; yy < y + h; ++yy) {
        const int* cc = comp.ptr<int>(yy);
        int* l = labels->ptr<int>(box.y + yy) + box.x;
        for (int xx = x; xx < x + w; ++xx)
          if (cc[xx] == c && l[xx] == 0) {
            l[xx] = id;
            ++changed;
          }
      }
    }
  }
  return changed;
}

int removeStrayComponents(double max_share, double min_gap_px, cv::Mat* labels) {
  if (labels->empty() || max_share <= 0) return 0;
  int changed = 0;
  for (int id : objectIds(*labels)) {
    const cv::Mat whole = *labels == id;
    const cv::Rect box = cv::boundingRect(whole);  // every piece, and the distances between them, lie inside
    cv::Mat comp, stats, centroids;
    const int n = cv::connectedComponentsWithStats(whole(box), comp, stats, centroids, 8, CV_32S);
    if (n <= 2) continue;  // one piece
    int big = 1;
    for (int c = 2; c < n; ++c)
      if (stats.at<int>(c, cv::CC_STAT_AREA) > stats.at<int>(big, cv::CC_STAT_AREA)) big = c;
    // distance (px) of every pixel to the largest piece
    cv::Mat gap;
    cv::distanceTransform(comp != big, gap, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const double limit = max_share * stats.at<int>(big, cv::CC_STAT_AREA);
    for (int c = 1; c < n; ++c) {
      if (c == big || stats.at<int>(c, cv::CC_STAT_AREA) >= limit) continue;
      const cv::Rect r(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                       stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
      double nearest = 0;
      cv::minMaxLoc(gap(r), &nearest, nullptr, nullptr, nullptr, comp(r) == c);
      if (nearest <= min_gap_px) continue;  // close to the body: a part of it cut off by a thin gap
      for (int y = r.y; y < r.y + r.height; ++y) {
        const int* cc = comp.ptr<int>(y);
        int* l = labels->ptr<int>(box.y + y) + box.x;
        for (int x = r.x; x < r.x + r.width; ++x)
          if (cc[x] == c) {
            l[x] = 0;
            ++changed;
          }
      }
    }
  }
  return changed;
}

int fillFromProjectedMasks(const Superpixels& sp, const std::map<int, cv::Mat>& masks, double min_inside,
                           double depth_tol, std::vector<int>* labels) {
  const int M = sp.size();
  if (static_cast<int>(labels->size()) != M || masks.empty()) return 0;
  // depth range of each object's superpixels
  std::map<int, std::pair<double, double>> range;
  for (int s = 0; s < M; ++s) {
    const int l = (*labels)[s];
    if (l <= 0 || !masks.count(l) || sp.sp[s].inv_depth <= 0) continue;
    const double z = 1.0 / sp.sp[s].inv_depth;
    auto [it, fresh] = range.emplace(l, std::make_pair(z, z));
    if (!fresh) it->second = {std::min(it->second.first, z), std::max(it->second.second, z)};
  }
  if (range.empty()) return 0;
  // pixels of each static superpixel inside each object's mask
  std::vector<int> total(M, 0);
  std::map<int, std::vector<int>> inside;
  for (const auto& [k, r] : range) inside[k].assign(M, 0);
  for (int y = 0; y < sp.labels.rows; ++y) {
    const int* lp = sp.labels.ptr<int>(y);
    for (int x = 0; x < sp.labels.cols; ++x) {
      const int s = lp[x];
      if ((*labels)[s] != 0) continue;
      ++total[s];
      for (auto& [k, in] : inside)
        if (masks.at(k).ptr<std::uint8_t>(y)[x]) ++in[s];
    }
  }
  int added = 0;
  for (int s = 0; s < M; ++s) {
    if ((*labels)[s] != 0 || total[s] == 0 || sp.sp[s].inv_depth <= 0) continue;
    const double z = 1.0 / sp.sp[s].inv_depth;
    for (const auto& [k, r] : range) {
      if (inside[k][s] < min_inside * total[s] || z < r.first - depth_tol || z > r.second + depth_tol) continue;
      (*labels)[s] = k;
      ++added;
      break;
    }
  }
  return added;
}

int applyProjectedMaskRule(const Superpixels& sp, const std::map<int, cv::Mat>& masks, double min_inside,
                           std::vector<int>* labels, const std::vector<int>* own_votes, int keep_votes) {
  const int M = sp.size();
  if (static_cast<int>(labels->size()) != M || masks.empty()) return 0;
  std::vector<int> inside(M, 0), total(M, 0);
  std::vector<const cv::Mat*> mask_of(M, nullptr);
  for (int s = 0; s < M; ++s) {
    const int l = (*labels)[s];
    if (l <= 0) continue;
    if (own_votes && keep_votes > 0 && static_cast<int>(own_votes->size()) == M && (*own_votes)[s] >= keep_votes)
      continue;
    auto it = masks.find(l);
    if (it != masks.end() && it->second.size() == sp.labels.size() && it->second.type() == CV_8U)
      mask_of[s] = &it->second;
  }
  for (int y = 0; y < sp.labels.rows; ++y) {
    const int* lp = sp.labels.ptr<int>(y);
    for (int x = 0; x < sp.labels.cols; ++x) {
      const int s = lp[x];
      if (!mask_of[s]) continue;
      ++total[s];
      if (mask_of[s]->ptr<std::uint8_t>(y)[x]) ++inside[s];
    }
  }
  int reverted = 0;
  for (int s = 0; s < M; ++s) {
    if (!mask_of[s] || total[s] == 0) continue;
    if (inside[s] < min_inside * total[s]) {
      (*labels)[s] = 0;
      ++reverted;
    }
  }
  return reverted;
}

cv::Mat labelImage(const Superpixels& sp, const std::vector<int>& sp_labels) {
  cv::Mat out(sp.labels.size(), CV_32S);
  for (int y = 0; y < out.rows; ++y) {
    const int* lp = sp.labels.ptr<int>(y);
    int* op = out.ptr<int>(y);
    for (int x = 0; x < out.cols; ++x) op[x] = sp_labels[lp[x]];
  }
  return out;
}

Result<FrameLabeler::Output> FrameLabeler::label(const cv::Mat& bgr, const cv::Mat& depth,
                                                 const std::vector<LabelledPoint>& points,
                                                 const std::map<int, cv::Mat>& masks) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Result<Superpixels> sp = slic_.compute(bgr, depth);
  if (!sp.ok()) return sp.error();
  const auto t1 = Clock::now();
  Output out;
  out.superpixels = std::move(sp.value());
  std::vector<int> own_votes;
  out.sp_labels = voteSuperpixelLabels(out.superpixels, points, params_.label_knn, &own_votes);
  if (params_.projected_mask_rule)
    out.rule_reverted = applyProjectedMaskRule(out.superpixels, masks, params_.projected_mask_min_inside,
                                               &out.sp_labels, &own_votes, params_.projected_mask_keep_votes);
  if (params_.projected_mask_rule && params_.projected_mask_fill)
    out.rule_filled = fillFromProjectedMasks(out.superpixels, masks, params_.projected_mask_min_inside,
                                             params_.projected_mask_fill_depth_m, &out.sp_labels);
  out.labels = labelImage(out.superpixels, out.sp_labels);
  const auto t2 = Clock::now();
  out.slic_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.label_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return out;
}

}  // namespace dymslam
