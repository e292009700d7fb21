#include "dymslam/segmentation/object_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "dymslam/core/lie.h"

namespace dymslam {

ObjectSurface::ObjectSurface(double voxel_m) : voxel_(voxel_m > 0 ? voxel_m : 0.02) {}

Eigen::Vector3i ObjectSurface::cell(const Eigen::Vector3d& p) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / voxel_)), static_cast<int>(std::floor(p.y() / voxel_)),
                         static_cast<int>(std::floor(p.z() / voxel_)));
}

std::int64_t ObjectSurface::key(const Eigen::Vector3i& c) const {
  // 21 bits per axis (about +-10 km at 1 cm): plenty for an object's frame
  const auto part = [](int v) { return static_cast<std::int64_t>(v + (1 << 20)) & ((1 << 21) - 1); };
  return (part(c.x()) << 42) | (part(c.y()) << 21) | part(c.z());
}

void ObjectSurface::fuse(const std::vector<SurfaceSample>& samples, const SE3& T_object_camera) {
  const Eigen::Matrix3d R = T_object_camera.linear();
  for (const SurfaceSample& s : samples) {
    if (!s.p.allFinite() || !s.n.allFinite()) continue;
    const Eigen::Vector3d p = T_object_camera * s.p;
    Voxel& v = voxels_[key(cell(p))];
    v.sum_p += p;
    v.sum_n += R * s.n;
    ++v.count;
  }
  updateNormals();
}

void ObjectSurface::updateNormals() {
  for (auto& [k, v] : voxels_) {
    const Eigen::Vector3d centre = v.sum_p / v.count;
    const Eigen::Vector3i c = cell(centre);
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = voxels_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == voxels_.end()) continue;
          const Eigen::Vector3d q = it->second.sum_p / it->second.count;
          m += q;
          S += q * q.transpose();
          ++n;
        }
    v.normal.setZero();
    if (n < 4) continue;
    m /= n;
    const Eigen::Matrix3d C = S / n - m * m.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    Eigen::Vector3d nrm = es.eigenvectors().col(0);
    if (nrm.dot(v.sum_n) < 0) nrm = -nrm;
    v.normal = nrm.normalized();
  }
}

bool ObjectSurface::nearest(const Eigen::Vector3d& p, const Eigen::Vector3d& normal, double min_cos, Eigen::Vector3d* q,
                            Eigen::Vector3d* n, int* count) const {
  const Eigen::Vector3i c = cell(p);
  double best = std::numeric_limits<double>::infinity();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = voxels_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
        if (it == voxels_.end()) continue;
        const Voxel& v = it->second;
        const Eigen::Vector3d m = v.sum_p / v.count;
        const double d = (m - p).squaredNorm();
        if (d >= best || v.normal.squaredNorm() < 0.5) continue;
        const Eigen::Vector3d& vn = v.normal;
        if (vn.dot(normal) < min_cos) continue;
        best = d;
        *q = m;
        *n = vn;
        if (count) *count = v.count;
      }
  return std::isfinite(best);
}

std::vector<SurfaceSample> ObjectSurface::points() const {
  std::vector<std::pair<std::int64_t, SurfaceSample>> all;
  all.reserve(voxels_.size());
  for (const auto& [k, v] : voxels_) {
    if (v.normal.squaredNorm() < 0.5) continue;
    all.push_back({k, SurfaceSample{v.sum_p / v.count, v.normal}});
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });  // deterministic order
  std::vector<SurfaceSample> out;
  out.reserve(all.size());
  for (auto& e : all) out.push_back(e.second);
  return out;
}

cv::Mat ObjectSurface::renderDepth(const SE3& T_camera_object, const StereoRig& rig, int min_count) const {
  cv::Mat depth(rig.height, rig.width, CV_32F, cv::Scalar(0));
  const Eigen::Matrix3d R = T_camera_object.linear();
  for (const auto& [k, v] : voxels_) {
    if (v.count < min_count || v.normal.squaredNorm() < 0.5) continue;
    const Eigen::Vector3d p = T_camera_object * (v.sum_p / v.count), n = R * v.normal;
    if (p.z() <= 0.05) continue;
    const double u = rig.fx * p.x() / p.z() + rig.cx, w = rig.fy * p.y() / p.z() + rig.cy;
    const int r = std::max(1, static_cast<int>(std::ceil(0.5 * voxel_ * rig.fx / p.z())));
    const double np = n.dot(p);
    for (int y = static_cast<int>(std::floor(w)) - r; y <= static_cast<int>(std::ceil(w)) + r; ++y)
      for (int x = static_cast<int>(std::floor(u)) - r; x <= static_cast<int>(std::ceil(u)) + r; ++x) {
        if (x < 0 || y < 0 || x >= rig.width || y >= rig.height) continue;
        const Eigen::Vector3d ray((x - rig.cx) / rig.fx, (y - rig.cy) / rig.fy, 1.0);
        const double nr = n.dot(ray);
        if (std::abs(nr) < 1e-6) continue;
        const double z = np / nr;  // the ray meets the voxel's plane
        const Eigen::Vector3d q = ray * z;
        if (z <= 0.05 || (q - p).norm() > 0.5 * voxel_ * std::sqrt(3.0)) continue;
        float& d = depth.at<float>(y, x);
        if (d == 0 || z < d) d = static_cast<float>(z);
      }
  }
  return depth;
}

void ObjectSurface::transform(const SE3& X) {
  std::unordered_map<std::int64_t, Voxel> moved;
  for (const auto& [k, v] : voxels_) {
    Voxel& m = moved[key(cell(X * (v.sum_p / v.count)))];
    m.sum_p += (X * (v.sum_p / v.count)) * v.count;
    m.sum_n += X.linear() * v.sum_n;
    m.count += v.count;
  }
  voxels_ = std::move(moved);
  updateNormals();
}

void ObjectSurface::merge(const ObjectSurface& other) {
  for (const auto& [k, v] : other.voxels_) {
    Voxel& m = voxels_[key(cell(v.sum_p / v.count))];
    m.sum_p += v.sum_p;
    m.sum_n += v.sum_n;
    m.count += v.count;
  }
  updateNormals();
}

SurfaceAlignResult alignToSurface(const ObjectSurface& model, const std::vector<SurfaceSample>& samples,
                                  const SE3& T_init, const StereoRig& rig, const SurfaceAlignOptions& opt) {
  SurfaceAlignResult res;
  res.T_object_camera = T_init;
  if (model.size() == 0 || samples.empty() || !(rig.bf() > 0)) return res;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  std::vector<double> sigma(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    sigma[i] = std::max(rig.depthSigma(samples[i].p.z(), opt.sigma_disparity_px), 0.25 * model.voxel());
  SE3 T = T_init;
  Mat6 H = Mat6::Zero();
  int inliers = 0;
  double sum_r2 = 0;
  for (int it = 0; it < opt.max_iterations; ++it) {
    H.setZero();
    Vec6 g = Vec6::Zero();
    inliers = 0;
    sum_r2 = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Eigen::Vector3d p = T * samples[i].p;
      Eigen::Vector3d q, n;
      int count = 1;
      // the frame's normal and the model's must agree: the other side of a thin part, or a voxel
      // astride an edge (its mean off both faces), is not a match
      if (!model.nearest(p, T.linear() * samples[i].n, opt.min_normal_cos, &q, &n, &count)) continue;
      const double gate = std::max(opt.gate_sigmas * sigma[i], 1.5 * model.voxel());
      if ((p - q).norm() > gate) continue;
      const double si = sigma[i] * std::sqrt(1.0 + 1.0 / std::max(1, count));
      const double r = n.dot(p - q) / si;
      Vec6 J;
      J.head<3>() = p.cross(n) / si;
      J.tail<3>() = n / si;
      const double a = std::abs(r), w = a <= opt.huber_sigmas ? 1.0 : opt.huber_sigmas / a;
      H += w * J * J.transpose();
      g += w * r * J;
      ++inliers;
      sum_r2 += r * r;
    }
    res.iterations = it + 1;
    if (inliers < opt.min_inliers) return res;
    const Vec6 delta = H.ldlt().solve(-g);
    if (!delta.allFinite()) return res;
    Twist xi;  // lie.h: linear part first
    xi.head<3>() = delta.tail<3>();
    xi.tail<3>() = delta.head<3>();
    // left perturbation in the object frame: the twist's translation is V(w) rho; for the
    // small steps here exp([w, v]) = [Exp(w), v] to first order, which is what H models
    T = se3Exp(xi) * T;
    if (delta.head<3>().norm() < 1e-6 && delta.tail<3>().norm() < 1e-6) break;
  }
  if (inliers < opt.min_inliers || inliers < opt.min_inlier_share * static_cast<double>(samples.size())) return res;
  res.ok = true;
  res.T_object_camera = T;
  res.inliers = inliers;
  res.rms_sigmas = std::sqrt(sum_r2 / inliers);
  // The residuals' spread beyond the modelled noise (a rougher model) widens the covariance.
  res.information = H / (std::max(1.0, opt.correlation) * std::max(1.0, res.rms_sigmas * res.rms_sigmas));
  return res;
}

}  // namespace dymslam
