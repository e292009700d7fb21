#include "dymslam/trajectory/euroc.h"

#include <filesystem>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/text_lines.h"

namespace dymslam {

namespace fs = std::filesystem;

Result<Trajectory> parseEurocGroundTruthCsv(const std::string& text, const std::string& name) {
  Trajectory traj;
  std::vector<double> v;
  Status s = detail::forEachDataLine(text, [&](int line, const std::string& l) -> Status {
    const std::string at = detail::where(name, line);
    if (!detail::parseNumbers(l, &v, ","))
      return Error{at + ": not a number in '" + detail::excerpt(l) + "'"};
    if (v.size() < 8)
      return Error{at + ": expected at least 8 values (t[ns] p_xyz q_wxyz), got " + std::to_string(v.size())};
    Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    if (q.norm() < 1e-6) return Error{at + ": zero quaternion"};
    q.normalize();
    StampedPose p;
    p.t = v[0] * 1e-9;
    p.T = SE3::Identity();
    p.T.linear() = q.toRotationMatrix();
    p.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    traj.push_back(p);
    return Status::Ok();
  });
  if (!s) return Error{s.message()};
  return traj;
}

Result<SE3> parseEurocTBS(const std::string& yaml_text, const std::string& name) {
  const size_t key = yaml_text.find("T_BS");
  if (key == std::string::npos) return Error{name + ": no T_BS entry"};
  const size_t data = yaml_text.find("data", key);
  if (data == std::string::npos) return Error{name + ": T_BS has no 'data' list"};
  const size_t open = yaml_text.find('[', data);
  const size_t close = open == std::string::npos ? open : yaml_text.find(']', open);
  if (close == std::string::npos) return Error{name + ": T_BS data list is not in [ ]"};
  std::string list = yaml_text.substr(open + 1, close - open - 1);
  for (char& c : list)
    if (c == '\n') c = ' ';
  std::vector<double> v;
  if (!detail::parseNumbers(list, &v, ","))
    return Error{name + ": T_BS data has a value that is not a number"};
  if (v.size() != 16)
    return Error{name + ": T_BS data has " + std::to_string(v.size()) + " values, expected 16"};
  Eigen::Matrix3d R;
  R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  SE3 T = SE3::Identity();
  T.linear() = nearestRotation(R);
  T.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
  return T;
}

static fs::path eurocRoot(const std::string& dir) {
  const fs::path d(dir);
  if (fs::exists(d / "mav0" / "state_groundtruth_estimate0" / "data.csv")) return d / "mav0";
  return d;
}

bool isEurocDir(const std::string& dir) {
  return fs::exists(eurocRoot(dir) / "state_groundtruth_estimate0" / "data.csv");
}

Result<Trajectory> loadEurocCameraGroundTruth(const std::string& dir) {
  const fs::path root = eurocRoot(dir);
  const std::string csv = (root / "state_groundtruth_estimate0" / "data.csv").string();
  const std::string yaml = (root / "cam0" / "sensor.yaml").string();
  Result<std::string> csv_text = readFile(csv);
  if (!csv_text) return Error{"cannot read EuRoC ground truth '" + csv + "': " + csv_text.message()};
  Result<std::string> yaml_text = readFile(yaml);
  if (!yaml_text) return Error{"cannot read EuRoC camera calibration '" + yaml + "': " + yaml_text.message()};
  Result<Trajectory> body = parseEurocGroundTruthCsv(*csv_text, csv);
  if (!body) return Error{body.message()};
  if (body->empty()) return Error{"'" + csv + "' has no poses"};
  Result<SE3> T_bs = parseEurocTBS(*yaml_text, yaml);
  if (!T_bs) return Error{T_bs.message()};
  Trajectory cam = std::move(*body);
  for (auto& p : cam) p.T = p.T * (*T_bs);
  return relativeToFirst(cam);
}

}  // namespace dymslam
