#include "dymslam/trajectory/trajectory.h"

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/text_lines.h"

namespace dymslam {

Result<std::vector<double>> readTimes(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{"cannot read times file '" + path + "': " + text.message()};
  std::vector<double> times;
  std::vector<double> v;
  Status s = detail::forEachDataLine(*text, [&](int line, const std::string& l) -> Status {
    if (!detail::parseNumbers(l, &v) || v.size() != 1)
      return Error{detail::where(path, line) + ": expected one timestamp, got '" + detail::excerpt(l) + "'"};
    times.push_back(v[0]);
    return Status::Ok();
  });
  if (!s) return Error{s.message()};
  return times;
}

Trajectory relativeToFirst(const Trajectory& traj) {
  Trajectory out = traj;
  if (traj.empty()) return out;
  const SE3 inv0 = traj.front().T.inverse();
  for (auto& p : out) p.T = inv0 * p.T;
  return out;
}

}  // namespace dymslam
