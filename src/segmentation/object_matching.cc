#include "dymslam/segmentation/object_matching.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <random>

#include "dymslam/segmentation/rigid_motion.h"

namespace dymslam {

int hamming256(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  for (int k = 0; k < 32; k += 8) {
    std::uint64_t x, y;
    std::copy(a + k, a + k + 8, reinterpret_cast<std::uint8_t*>(&x));
    std::copy(b + k, b + k + 8, reinterpret_cast<std::uint8_t*>(&y));
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

Eigen::Vector3d featureCentroid(const TrackedFrame& frame, const std::vector<int>& features) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i : features)
    if (frame.features[i].hasDepth()) {
      c += frame.features[i].p_cur;
      ++n;
    }
  return n ? Eigen::Vector3d(c / n) : c;
}

namespace {

// The two smallest distances seen and the argument of the smallest.
struct BestTwo {
  int best = INT_MAX, second = INT_MAX;
  long arg = -1;
  void add(int d, long a) {
    if (d < best) {
      second = best;
      best = d;
      arg = a;
    } else if (d < second) {
      second = d;
    }
  }
  bool passes(int max_hamming, double ratio) const {
    return arg >= 0 && best <= max_hamming && (second == INT_MAX || best < ratio * second);
  }
};

// The stored point (with a descriptor) nearest to `desc` in Hamming distance.
BestTwo nearestStoredPoint(const ObjectPoints& points, const std::uint8_t* desc) {
  BestTwo b;
  for (const auto& [key, p] : points)
    if (p.has_desc) b.add(hamming256(p.desc.data(), desc), key);
  return b;
}

bool hasDescriptors(const TrackedFrame& frame) {
  return frame.descriptors.rows == static_cast<int>(frame.features.size()) && frame.descriptors.cols == 32 &&
         frame.descriptors.type() == CV_8U;
}

}  // namespace

std::vector<ObjectPointMatch> matchByProjection(const ObjectPoints& points, const SE3& T_camera_object,
                                                const TrackedFrame& frame, const StereoRig& rig,
                                                const std::vector<char>& claimed, double radius_px, int max_hamming,
                                                double ratio, std::uint64_t max_age) {
  std::vector<ObjectPointMatch> out;
  if (!hasDescriptors(frame) || frame.features.empty()) return out;
  // Features on a grid of cells of radius_px.
  const double cell = std::max(4.0, radius_px);
  const int gw = static_cast<int>(std::ceil(rig.width / cell)) + 1, gh = static_cast<int>(std::ceil(rig.height / cell)) + 1;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(gw) * gh);
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const Feature& f = frame.features[i];
    if ((i < claimed.size() && claimed[i]) || !f.hasDepth() || f.u_right < 0) continue;
    const int gx = std::clamp(static_cast<int>(f.kp.pt.x / cell), 0, gw - 1);
    const int gy = std::clamp(static_cast<int>(f.kp.pt.y / cell), 0, gh - 1);
    grid[gy * gw + gx].push_back(static_cast<int>(i));
  }
  std::vector<int> taken_by(frame.features.size(), -1);  // feature -> match index
  std::vector<int> taken_dist;
  for (const auto& [key, p] : points) {
    if (!p.has_desc || frame.index > p.last_seen + max_age) continue;
    const Eigen::Vector3d pc = T_camera_object * p.p_obj;
    if (pc.z() <= 0.05) continue;
    const double u = rig.fx * pc.x() / pc.z() + rig.cx, v = rig.fy * pc.y() / pc.z() + rig.cy;
    if (u < 0 || v < 0 || u >= rig.width || v >= rig.height) continue;
    const int gx = static_cast<int>(u / cell), gy = static_cast<int>(v / cell);
    BestTwo b;
    for (int y = std::max(0, gy - 1); y <= std::min(gh - 1, gy + 1); ++y)
      for (int x = std::max(0, gx - 1); x <= std::min(gw - 1, gx + 1); ++x)
        for (int i : grid[y * gw + x]) {
          const Feature& f = frame.features[i];
          const double du = f.kp.pt.x - u, dv = f.kp.pt.y - v;
          if (du * du + dv * dv > radius_px * radius_px) continue;
          if (std::abs(f.depth - pc.z()) > 0.1 + 0.1 * pc.z()) continue;
          b.add(hamming256(p.desc.data(), frame.descriptors.ptr<std::uint8_t>(i)), i);
        }
    if (!b.passes(max_hamming, ratio)) continue;
    const int best_i = static_cast<int>(b.arg), best = b.best;
    if (taken_by[best_i] >= 0) {  // one point per feature: the closer descriptor wins
      if (taken_dist[taken_by[best_i]] <= best) continue;
      out[taken_by[best_i]].key = key;
      taken_dist[taken_by[best_i]] = best;
      continue;
    }
    taken_by[best_i] = static_cast<int>(out.size());
    taken_dist.push_back(best);
    out.push_back({best_i, key});
  }
  return out;
}

bool relocaliseObject(const ObjectPoints& points, const TrackedFrame& frame, const std::vector<int>& features,
                      const StereoRig& rig, int max_hamming, double ratio, double inlier_px, int min_inliers,
                      std::uint32_t seed, SE3* T_camera_object, std::vector<ObjectPointMatch>* inliers) {
  inliers->clear();
  if (!hasDescriptors(frame) || points.empty()) return false;
  // One feature per stored point: the one nearest in descriptor space.
  std::map<long, std::pair<int, int>> by_key;  // key -> (hamming, feature)
  for (int i : features) {
    const Feature& f = frame.features[i];
    if (!f.hasDepth() || f.u_right < 0) continue;
    const BestTwo b = nearestStoredPoint(points, frame.descriptors.ptr<std::uint8_t>(i));
    if (!b.passes(max_hamming, ratio)) continue;
    auto [it, fresh] = by_key.emplace(b.arg, std::make_pair(b.best, i));
    if (!fresh && b.best < it->second.first) it->second = {b.best, i};
  }
  std::vector<ObjectPointMatch> m;
  std::vector<Eigen::Vector3d> src, dst, obs;
  for (const auto& [key, hf] : by_key) {
    const Feature& f = frame.features[hf.second];
    m.push_back({hf.second, key});
    src.push_back(points.at(key).p_obj);
    dst.push_back(f.p_cur);
    obs.emplace_back(f.kp.pt.x, f.kp.pt.y, f.u_right);
  }
  const int n = static_cast<int>(m.size());
  if (n < std::max(3, min_inliers)) return false;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  SE3 best_T = SE3::Identity();
  int best_count = 0;
  for (int it = 0; it < 200; ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    SE3 T;
    if (!alignPointSets({src[a], src[b], src[c]}, {dst[a], dst[b], dst[c]}, &T)) continue;
    int count = 0;
    for (int k = 0; k < n; ++k) count += stereoReprojectionError(rig, T, src[k], obs[k]) <= inlier_px;
    if (count > best_count) {
      best_count = count;
      best_T = T;
    }
  }
  if (best_count < min_inliers) return false;
  std::vector<Eigen::Vector3d> s2, o2;
  for (int k = 0; k < n; ++k)
    if (stereoReprojectionError(rig, best_T, src[k], obs[k]) <= inlier_px) {
      s2.push_back(src[k]);
      o2.push_back(obs[k]);
    }
  refineStereoMotion(rig, s2, o2, std::max(1.0, inlier_px / 2), 8, &best_T);
  for (int k = 0; k < n; ++k)
    if (stereoReprojectionError(rig, best_T, src[k], obs[k]) <= inlier_px) inliers->push_back(m[k]);
  if (static_cast<int>(inliers->size()) < min_inliers) {
    inliers->clear();
    return false;
  }
  *T_camera_object = best_T;
  return true;
}

bool pointExtent(const ObjectPoints& points, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  std::vector<double> ax[3];
  for (const auto& [key, p] : points)
    if (p.n >= 3)
      for (int a = 0; a < 3; ++a) ax[a].push_back(p.p_obj[a]);
  const std::size_t n = ax[0].size();
  if (n < 10) return false;
  const std::size_t k = n * 2 / 100;
  for (int a = 0; a < 3; ++a) {
    std::nth_element(ax[a].begin(), ax[a].begin() + k, ax[a].end());
    (*lo)[a] = ax[a][k];
    std::nth_element(ax[a].begin(), ax[a].begin() + (n - 1 - k), ax[a].end());
    (*hi)[a] = ax[a][n - 1 - k];
  }
  return true;
}

double clusterVelocityRatio(const Eigen::Vector3d& v_cluster, const Eigen::Vector3d& v_object, const Eigen::Vector3d& ray,
                            double z, std::size_t n, int frames, const StereoRig& rig, double rel, double abs_m,
                            double sigma_d_px) {
  const double tol = rel * std::max(v_cluster.norm(), v_object.norm()) + abs_m;
  const Eigen::Vector3d d = v_cluster - v_object;
  const double along = d.dot(ray);
  const double across = (d - along * ray).norm();
  const double sigma_z =
      rig.depthSigma(z, sigma_d_px) * std::sqrt(2.0 / static_cast<double>(std::max<std::size_t>(1, n))) / std::max(1, frames);
  return std::max(across / tol, std::abs(along) / (tol + 3 * sigma_z));
}

bool clusterVelocityAgrees(const Eigen::Vector3d& v_cluster, const Eigen::Vector3d& v_object,
                           const Eigen::Vector3d& ray, double z, std::size_t n, int frames, const StereoRig& rig,
                           double rel, double abs_m, double sigma_d_px) {
  return clusterVelocityRatio(v_cluster, v_object, ray, z, n, frames, rig, rel, abs_m, sigma_d_px) <= 1.0;
}

double descriptorShare(const ObjectPoints& points, const TrackedFrame& frame, const std::vector<int>& features,
                       int max_hamming, double ratio) {
  if (!hasDescriptors(frame) || features.empty() ||
      std::none_of(points.begin(), points.end(), [](const auto& kp) { return kp.second.has_desc; }))
    return -1;
  int good = 0;
  for (int i : features) good += nearestStoredPoint(points, frame.descriptors.ptr<std::uint8_t>(i)).passes(max_hamming, ratio);
  return static_cast<double>(good) / features.size();
}

int alignToModel(const ObjectPoints& points, const SE3& T_camera_object, const std::vector<Eigen::Vector3d>& pts_cam,
                 double search_m, double step_m, Eigen::Vector3d* shift) {
  if (points.empty() || pts_cam.empty() || step_m <= 0) return 0;
  std::vector<Eigen::Vector3d> model;
  model.reserve(points.size());
  for (const auto& [k, p] : points) model.push_back(T_camera_object * p.p_obj);
  // Occupancy grid of the model with voxel size v; the best shift on a grid of step v
  // within +-range around `center` (ties: the one nearer the center).
  auto search = [&](const Eigen::Vector3d& center, double range, double v, int* hits) {
    auto key = [v](const Eigen::Vector3d& p) {
      const long x = static_cast<long>(std::floor(p.x() / v)), y = static_cast<long>(std::floor(p.y() / v)),
                 z = static_cast<long>(std::floor(p.z() / v));
      return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L);
    };
    std::unordered_map<long, Eigen::Vector3d> occ;
    for (const Eigen::Vector3d& m : model) occ.emplace(key(m), m);
    const int n = static_cast<int>(std::lround(range / v));
    int best = 0;
    Eigen::Vector3d best_t = center;
    for (int ix = -n; ix <= n; ++ix)
      for (int iy = -n; iy <= n; ++iy)
        for (int iz = -n; iz <= n; ++iz) {
          const Eigen::Vector3d t = center + Eigen::Vector3d(ix, iy, iz) * v;
          int h = 0;
          for (const Eigen::Vector3d& p : pts_cam) h += occ.count(key(p + t)) != 0;
          if (h > best || (h == best && h > 0 && (t - center).squaredNorm() < (best_t - center).squaredNorm())) {
            best = h;
            best_t = t;
          }
        }
    // the mean offset of the landing points to the model points of their voxels
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    int m = 0;
    for (const Eigen::Vector3d& p : pts_cam) {
      const auto it = occ.find(key(p + best_t));
      if (it == occ.end()) continue;
      d += it->second - (p + best_t);
      ++m;
    }
    *hits = best;
    return Eigen::Vector3d(best_t + (m ? Eigen::Vector3d(d / m) : Eigen::Vector3d::Zero()));
  };
  // coarse (2 x step) over the whole range, then fine around the coarse answer
  int hits = 0;
  const Eigen::Vector3d coarse = search(Eigen::Vector3d::Zero(), search_m, 2 * step_m, &hits);
  if (hits == 0) return 0;
  const Eigen::Vector3d fine = search(coarse, 2 * step_m, step_m, &hits);
  if (hits == 0) return 0;
  *shift = fine;
  return hits;
}

}  // namespace dymslam
