#include "dymslam/io/zed_conf.h"

#include "dymslam/core/text_excerpt.h"

#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "dymslam/core/atomic_file.h"
#include "text_util.h"

namespace dymslam {

using namespace io_detail;

Result<ZedResolution> parseZedResolution(const std::string& name) {
  const std::string n = toLower(trim(name));
  if (n == "vga") return ZedResolution::kVGA;
  if (n == "hd720" || n == "hd") return ZedResolution::kHD720;
  if (n == "hd1080" || n == "fhd") return ZedResolution::kHD1080;
  if (n == "hd2k" || n == "2k") return ZedResolution::kHD2K;
  return Error{"unknown ZED resolution '" + textExcerpt(name) + "' (expected vga, hd720, hd1080 or hd2k)"};
}

const char* zedSectionSuffix(ZedResolution res) {
  switch (res) {
    case ZedResolution::kVGA: return "VGA";
    case ZedResolution::kHD720: return "HD";
    case ZedResolution::kHD1080: return "FHD";
    case ZedResolution::kHD2K: return "2K";
  }
  return "HD";
}

int zedWidth(ZedResolution res) {
  switch (res) {
    case ZedResolution::kVGA: return 672;
    case ZedResolution::kHD720: return 1280;
    case ZedResolution::kHD1080: return 1920;
    case ZedResolution::kHD2K: return 2208;
  }
  return 0;
}

int zedHeight(ZedResolution res) {
  switch (res) {
    case ZedResolution::kVGA: return 376;
    case ZedResolution::kHD720: return 720;
    case ZedResolution::kHD1080: return 1080;
    case ZedResolution::kHD2K: return 1242;
  }
  return 0;
}

Result<StereoCalibration> parseZedConf(const std::string& text, const std::string& path, ZedResolution res) {
  // section -> key -> (value text, line number)
  std::map<std::string, std::map<std::string, std::pair<std::string, size_t>>> ini;
  std::string section;
  const std::vector<std::string> lines = splitLines(text);
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    const std::string line = trim(lines[ln]);
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[') {
      if (line.back() != ']') return Error{path + ": line " + std::to_string(ln + 1) + ": malformed section header"};
      section = trim(line.substr(1, line.size() - 2));
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos)
      return Error{path + ": line " + std::to_string(ln + 1) + ": expected key=value, got '" + textExcerpt(line) + "'"};
    ini[section][toLower(trim(line.substr(0, eq)))] = {trim(line.substr(eq + 1)), ln + 1};
  }

  const std::string suf = zedSectionSuffix(res);
  std::vector<std::string> errors;
  auto get = [&](const std::string& sec, const std::string& key, std::optional<double> def) -> double {
    auto s = ini.find(sec);
    if (s == ini.end()) return def.value_or(0);  // missing sections reported below
    auto k = s->second.find(toLower(key));
    if (k == s->second.end()) {
      if (!def) errors.push_back("[" + sec + "] " + key + ": missing");
      return def.value_or(0);
    }
    auto v = parseDouble(k->second.first);
    if (!v) {
      errors.push_back("[" + sec + "] " + key + " (line " + std::to_string(k->second.second) + "): '" +
                       k->second.first + "' is not a number");
      return 0;
    }
    return *v;
  };
  for (const std::string& sec : {"LEFT_CAM_" + suf, "RIGHT_CAM_" + suf, std::string("STEREO")})
    if (!ini.count(sec)) errors.push_back("section [" + sec + "] missing");

  StereoCalibration c;
  CameraIntrinsics* cams[2] = {&c.left, &c.right};
  const std::string names[2] = {"LEFT_CAM_" + suf, "RIGHT_CAM_" + suf};
  for (int i = 0; i < 2; ++i) {
    CameraIntrinsics& ci = *cams[i];
    ci.width = zedWidth(res);
    ci.height = zedHeight(res);
    ci.fx = get(names[i], "fx", std::nullopt);
    ci.fy = get(names[i], "fy", std::nullopt);
    ci.cx = get(names[i], "cx", std::nullopt);
    ci.cy = get(names[i], "cy", std::nullopt);
    ci.dist = {get(names[i], "k1", 0.0), get(names[i], "k2", 0.0), get(names[i], "p1", 0.0),
               get(names[i], "p2", 0.0), get(names[i], "k3", 0.0)};
  }
  // Older files suffix TY/TZ with the resolution; newer ones do not.
  auto stereo = [&](const std::string& key, std::optional<double> def) {
    auto s = ini.find("STEREO");
    if (s != ini.end() && s->second.count(toLower(key + "_" + suf))) return get("STEREO", key + "_" + suf, def);
    return get("STEREO", key, def);
  };
  const double baseline_mm = get("STEREO", "Baseline", std::nullopt);
  const double ty = stereo("TY", 0.0), tz = stereo("TZ", 0.0);
  const double rx = get("STEREO", "RX_" + suf, 0.0), cvv = get("STEREO", "CV_" + suf, 0.0),
               rz = get("STEREO", "RZ_" + suf, 0.0);
  if (!errors.empty()) {
    std::ostringstream ss;
    ss << path << ": bad ZED calibration for resolution " << suf << ":";
    for (const auto& e : errors) ss << "\n  " << e;
    return Error{ss.str()};
  }
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << rx, cvv, rz), R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Re(i, j) = R.at<double>(i, j);
  c.T_left_right.linear() = Re;
  c.T_left_right.translation() = Eigen::Vector3d(baseline_mm, ty, tz) / 1000.0;
  c.rectified = false;
  if (Status s = c.check(true); !s) return Error{path + ": " + s.message()};
  return c;
}

Result<StereoCalibration> loadZedConf(const std::string& path, ZedResolution res) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{path + ": cannot read ZED calibration (" + text.message() + ")"};
  return parseZedConf(*text, path, res);
}

}  // namespace dymslam
