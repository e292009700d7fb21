#include "dymslam/trajectory/kitti.h"

#include <cstdio>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/text_lines.h"

namespace dymslam {

std::string formatKittiLine(const SE3& T) {
  const Eigen::Matrix<double, 3, 4> M = T.matrix().topRows<3>();
  std::string out;
  char buf[32];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), "%.9e", M(r, c));
      if (!out.empty()) out += ' ';
      out += buf;
    }
  return out;
}

SE3 poseFrom3x4(const double* v) {
  Eigen::Matrix3d R;
  R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  SE3 T = SE3::Identity();
  T.linear() = nearestRotation(R);
  T.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
  return T;
}

Result<std::vector<SE3>> parseKittiPoses(const std::string& text, const std::string& name) {
  std::vector<SE3> poses;
  std::vector<double> v;
  Status s = detail::forEachDataLine(text, [&](int line, const std::string& l) -> Status {
    if (!detail::parseNumbers(l, &v))
      return Error{detail::where(name, line) + ": not a number in '" + detail::excerpt(l) + "'"};
    if (v.size() != 12)
      return Error{detail::where(name, line) + ": expected 12 numbers (3x4 row-major), got " +
                   std::to_string(v.size())};
    poses.push_back(poseFrom3x4(v.data()));
    return Status::Ok();
  });
  if (!s) return Error{s.message()};
  return poses;
}

Result<std::vector<SE3>> readKittiPoses(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{"cannot read KITTI poses '" + path + "': " + text.message()};
  return parseKittiPoses(*text, path);
}

Result<Trajectory> readKitti(const std::string& poses_path, const std::string& times_path) {
  Result<std::vector<SE3>> poses = readKittiPoses(poses_path);
  if (!poses) return Error{poses.message()};
  std::vector<double> times;
  if (!times_path.empty()) {
    Result<std::vector<double>> t = readTimes(times_path);
    if (!t) return Error{t.message()};
    times = std::move(*t);
    if (times.size() != poses->size())
      return Error{"'" + poses_path + "' has " + std::to_string(poses->size()) + " poses but '" + times_path +
                   "' has " + std::to_string(times.size()) + " times"};
  }
  Trajectory traj(poses->size());
  for (size_t i = 0; i < traj.size(); ++i) {
    traj[i].t = times.empty() ? static_cast<double>(i) : times[i];
    traj[i].T = (*poses)[i];
  }
  return traj;
}

Status writeKitti(const std::string& path, const std::vector<SE3>& poses) {
  std::string out;
  for (const auto& T : poses) out += formatKittiLine(T) + '\n';
  return writeFileAtomic(path, out);
}

}  // namespace dymslam
