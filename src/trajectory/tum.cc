#include "dymslam/trajectory/tum.h"

#include <cstdio>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/text_lines.h"

namespace dymslam {

std::string formatTumLine(double t, const SE3& T) {
  const Eigen::Quaterniond q(T.rotation());
  const Eigen::Vector3d p = T.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g", t, p.x(), p.y(), p.z(), q.x(),
                q.y(), q.z(), q.w());
  return buf;
}

std::string formatTum(const Trajectory& traj) {
  std::string out;
  out.reserve(traj.size() * 100);
  for (const auto& p : traj) {
    out += formatTumLine(p.t, p.T);
    out += '\n';
  }
  return out;
}

Result<Trajectory> parseTum(const std::string& text, const std::string& name) {
  Trajectory traj;
  std::vector<double> v;
  Status s = detail::forEachDataLine(text, [&](int line, const std::string& l) -> Status {
    if (!detail::parseNumbers(l, &v))
      return Error{detail::where(name, line) + ": not a number in '" + detail::excerpt(l) + "'"};
    if (v.size() != 8)
      return Error{detail::where(name, line) + ": expected 8 numbers (t tx ty tz qx qy qz qw), got " +
                   std::to_string(v.size())};
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double n = q.norm();
    if (n < 1e-6) return Error{detail::where(name, line) + ": zero quaternion"};
    q.coeffs() /= n;
    StampedPose p;
    p.t = v[0];
    p.T = SE3::Identity();
    p.T.linear() = q.toRotationMatrix();
    p.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    traj.push_back(p);
    return Status::Ok();
  });
  if (!s) return Error{s.message()};
  return traj;
}

Result<Trajectory> readTum(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{"cannot read TUM trajectory '" + path + "': " + text.message()};
  return parseTum(*text, path);
}

Status writeTum(const std::string& path, const Trajectory& traj) {
  return writeFileAtomic(path, formatTum(traj));
}

}  // namespace dymslam
