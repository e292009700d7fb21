#include "dymslam/eval/map_metrics.h"

#include <cmath>

namespace dymslam {

GhostStats staticMapGhostStats(const std::vector<Eigen::Vector3f>& points_world, const std::vector<GtDepthFrame>& frames,
                               const StereoRig& rig, double tol_px) {
  GhostStats s;
  s.points = points_world.size();
  const std::size_t n = points_world.size();
  std::vector<std::uint16_t> known(n, 0), ghost(n, 0), stat(n, 0), cons(n, 0);
  const double bf = rig.bf();
  for (const GtDepthFrame& f : frames) {
    if (f.depth.empty()) continue;
    const bool mm = f.depth.type() == CV_16U;
    if (!mm && f.depth.type() != CV_32F) continue;
    const bool have_mask = !f.mask.empty() && f.mask.size() == f.depth.size() && f.mask.type() == CV_8U;
    const SE3 T_cw = f.T_world_camera.inverse();
    const Eigen::Matrix3f R = T_cw.linear().cast<float>();
    const Eigen::Vector3f t = T_cw.translation().cast<float>();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = R * points_world[i] + t;
      if (p.z() <= 0.05f) continue;
      const int u = static_cast<int>(std::lround(rig.fx * p.x() / p.z() + rig.cx));
      const int v = static_cast<int>(std::lround(rig.fy * p.y() / p.z() + rig.cy));
      if (u < 0 || u >= f.depth.cols || v < 0 || v >= f.depth.rows) continue;
      const double z = mm ? f.depth.at<std::uint16_t>(v, u) / 1000.0 : f.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const int m = have_mask ? f.mask.at<std::uint8_t>(v, u) : 0;
      if (m == 255) continue;
      const double d_true = bf / z, d_map = bf / p.z();
      ++known[i];
      if (d_map > d_true + tol_px) ++ghost[i];
      if (m == 0) {
        ++stat[i];
        ++s.landings;
        if (std::abs(d_map - d_true) <= tol_px) {
          ++cons[i];
          ++s.consistent_landings;
        }
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (known[i]) {
      ++s.evaluated;
      if (2 * ghost[i] >= known[i]) ++s.ghosts;
    }
    if (stat[i]) {
      ++s.evaluated_static;
      if (2 * cons[i] >= stat[i]) ++s.consistent;
    }
  }
  return s;
}

}  // namespace dymslam
