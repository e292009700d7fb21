#include "dymslam/eval/dense_metrics.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "dymslam/io/kitti_calib.h"

namespace dymslam {

namespace fs = std::filesystem;

namespace {

// 21 bits per axis, offset so that negative cell indices pack too.
std::uint64_t packCell(long x, long y, long z) {
  constexpr long kOff = 1L << 20;
  constexpr std::uint64_t kMask = (1ULL << 21) - 1;
  return ((static_cast<std::uint64_t>(x + kOff) & kMask) << 42) |
         ((static_cast<std::uint64_t>(y + kOff) & kMask) << 21) |
         (static_cast<std::uint64_t>(z + kOff) & kMask);
}

long cellOf(float v, double cell) { return static_cast<long>(std::floor(v / cell)); }

std::string framePath(const std::string& dir, const char* sub, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return (fs::path(dir) / sub / name).string();
}

}  // namespace

PointGrid::PointGrid(const std::vector<Eigen::Vector3f>& points, double radius)
    : points_(points), cell_(radius > 0 ? radius : 1e-3), r2_(static_cast<float>(radius * radius)) {
  cells_.reserve(points_.size() / 4 + 1);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3f& p = points_[i];
    if (!p.allFinite()) continue;
    cells_[packCell(cellOf(p.x(), cell_), cellOf(p.y(), cell_), cellOf(p.z(), cell_))].push_back(
        static_cast<std::uint32_t>(i));
  }
}

std::uint64_t PointGrid::key(int x, int y, int z) const { return packCell(x, y, z); }

bool PointGrid::hasNeighbour(const Eigen::Vector3f& p) const {
  if (!p.allFinite()) return false;
  const long cx = cellOf(p.x(), cell_), cy = cellOf(p.y(), cell_), cz = cellOf(p.z(), cell_);
  for (long dx = -1; dx <= 1; ++dx)
    for (long dy = -1; dy <= 1; ++dy)
      for (long dz = -1; dz <= 1; ++dz) {
        auto it =
            cells_.find(key(static_cast<int>(cx + dx), static_cast<int>(cy + dy), static_cast<int>(cz + dz)));
        if (it == cells_.end()) continue;
        for (std::uint32_t i : it->second)
          if ((points_[i] - p).squaredNorm() <= r2_) return true;
      }
  return false;
}

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel) {
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    const std::uint64_t k = packCell(cellOf(p.x(), voxel), cellOf(p.y(), voxel), cellOf(p.z(), voxel));
    auto [it, inserted] = index.emplace(k, sum.size());
    if (inserted) {
      sum.push_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    sum[it->second] += p.cast<double>();
    ++count[it->second];
  }
  std::vector<Eigen::Vector3f> out(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) out[i] = (sum[i] / count[i]).cast<float>();
  return out;
}

CoverageStats modelCoverage(const std::vector<Eigen::Vector3f>& gt_samples,
                            const std::vector<Eigen::Vector3f>& model, double radius) {
  CoverageStats s;
  s.gt_samples = gt_samples.size();
  s.model_points = model.size();
  const PointGrid model_grid(model, radius), gt_grid(gt_samples, radius);
  for (const auto& p : gt_samples) s.gt_covered += model_grid.hasNeighbour(p);
  for (const auto& p : model) s.model_near += gt_grid.hasNeighbour(p);
  return s;
}

void appendObjectSurface(const cv::Mat& depth, const cv::Mat& mask, int object_id, const SE3& T_world_camera,
                         const SE3& T_world_object, const StereoRig& rig, std::vector<Eigen::Vector3f>* out) {
  if (depth.empty() || mask.size() != depth.size() || mask.type() != CV_8U) return;
  const bool mm = depth.type() == CV_16U;
  if (!mm && depth.type() != CV_32F) return;
  const SE3 T_oc = T_world_object.inverse() * T_world_camera;
  const Eigen::Matrix3f R = T_oc.linear().cast<float>();
  const Eigen::Vector3f t = T_oc.translation().cast<float>();
  for (int v = 0; v < depth.rows; ++v) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (m[u] != object_id) continue;
      const float z = mm ? depth.at<std::uint16_t>(v, u) * 0.001f : depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const Eigen::Vector3f pc(static_cast<float>((u - rig.cx) / rig.fx) * z,
                               static_cast<float>((v - rig.cy) / rig.fy) * z, z);
      out->push_back(R * pc + t);
    }
  }
}

bool hasGtDense(const std::string& gt_dir) {
  const fs::path d(gt_dir);
  return fs::exists(d / "calib.txt") && fs::is_directory(d / "depth") && fs::is_directory(d / "masks");
}

Result<StereoRig> loadGtDenseRig(const std::string& gt_dir) {
  const std::string calib_path = (fs::path(gt_dir) / "calib.txt").string();
  Result<StereoCalibration> c = loadKittiCalib(calib_path, false);
  if (!c) return Error{c.message()};
  StereoRig rig;
  rig.fx = c->left.fx;
  rig.fy = c->left.fy;
  rig.cx = c->left.cx;
  rig.cy = c->left.cy;
  rig.baseline = c->baseline();
  const std::string d0 = framePath(gt_dir, "depth", 0);
  const cv::Mat d = cv::imread(d0, cv::IMREAD_UNCHANGED);
  if (d.empty()) return Error{"cannot read '" + d0 + "' (needed for the image size)"};
  rig.width = d.cols;
  rig.height = d.rows;
  Status s = rig.check();
  if (!s) return Error{"'" + calib_path + "': " + s.message()};
  return rig;
}

Result<const GtDenseFrame*> GtDenseFrames::get(int frame) {
  auto it = frames_.find(frame);
  if (it != frames_.end()) return &it->second;
  GtDenseFrame f;
  const std::string dp = framePath(dir_, "depth", frame), mp = framePath(dir_, "masks", frame);
  if (fs::exists(dp) && fs::exists(mp)) {
    f.depth = cv::imread(dp, cv::IMREAD_UNCHANGED);
    f.mask = cv::imread(mp, cv::IMREAD_UNCHANGED);
    if (f.depth.type() != CV_16UC1) return Error{"'" + dp + "': expected a 16-bit single-channel depth PNG"};
    if (f.mask.type() != CV_8UC1) return Error{"'" + mp + "': expected an 8-bit single-channel mask PNG"};
    if (f.depth.cols != rig_.width || f.depth.rows != rig_.height || f.mask.size() != f.depth.size())
      return Error{"'" + dp + "' / '" + mp + "': size differs from depth/000000.png"};
    f.found = true;
  }
  return &frames_.emplace(frame, std::move(f)).first->second;
}

Result<StaticMapEval> evaluateStaticMapAgainstGt(const std::vector<Eigen::Vector3f>& points_world,
                                                 const Trajectory& gt_camera, GtDenseFrames* frames,
                                                 int every, double tol_px) {
  StaticMapEval out;
  std::vector<GtDepthFrame> used;
  for (std::size_t f = 0; f < gt_camera.size(); f += static_cast<std::size_t>(std::max(every, 1))) {
    Result<const GtDenseFrame*> g = frames->get(static_cast<int>(f));
    if (!g) return Error{g.message()};
    if (!g.value()->found) continue;
    used.push_back({gt_camera[f].T, g.value()->depth, g.value()->mask});
  }
  out.frames = static_cast<int>(used.size());
  out.stats = staticMapGhostStats(points_world, used, frames->rig(), tol_px);
  return out;
}

Result<std::vector<Eigen::Vector3f>> gtObjectSamples(const std::vector<ObjectObservation>& obs, int id,
                                                     const Trajectory& gt_camera, GtDenseFrames* frames,
                                                     int every, double voxel) {
  std::vector<Eigen::Vector3f> pts;
  for (const ObjectObservation& ob : obs) {
    if (ob.frame % std::max(every, 1) != 0 || ob.frame < 0 || ob.frame >= static_cast<int>(gt_camera.size()))
      continue;
    Result<const GtDenseFrame*> g = frames->get(ob.frame);
    if (!g) return Error{g.message()};
    if (!g.value()->found) continue;
    appendObjectSurface(g.value()->depth, g.value()->mask, id, gt_camera[ob.frame].T, ob.T_world_object,
                        frames->rig(), &pts);
  }
  return voxelDownsample(pts, voxel);
}

}  // namespace dymslam
