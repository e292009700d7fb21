#include "dymslam/io/kitti_calib.h"

#include "dymslam/core/text_excerpt.h"

#include <array>
#include <cmath>
#include <map>

#include "dymslam/core/atomic_file.h"
#include "text_util.h"

namespace dymslam {

using namespace io_detail;

Result<StereoCalibration> parseKittiCalib(const std::string& text, const std::string& path, bool gray) {
  auto fail = [&](const std::string& m) { return Error{path + ": " + m}; };
  std::map<std::string, std::array<double, 12>> P;
  const std::vector<std::string> lines = splitLines(text);
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    const std::string line = trim(lines[ln]);
    if (line.empty() || line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;  // tolerate unknown lines without a key
    std::string key = trim(line.substr(0, colon));
    // KITTI raw / scene-flow calib_cam_to_cam.txt names them P_rect_00..P_rect_03.
    if (key.size() == 9 && startsWith(key, "P_rect_0")) key = std::string("P") + key[8];
    if (key.size() != 2 || key[0] != 'P' || key[1] < '0' || key[1] > '3') continue;  // Tr, R0_rect, ...
    const std::vector<std::string> toks = splitWhitespace(line.substr(colon + 1));
    const std::string where = "line " + std::to_string(ln + 1) + " (" + key + ")";
    if (toks.size() != 12)
      return fail(where + ": expected 12 numbers, got " + std::to_string(toks.size()));
    std::array<double, 12> m{};
    for (int i = 0; i < 12; ++i) {
      auto v = parseDouble(toks[i]);
      if (!v) return fail(where + ": '" + textExcerpt(toks[i]) + "' is not a number");
      m[i] = *v;
    }
    if (P.count(key)) return fail(where + ": " + key + " given twice");
    P[key] = m;
  }
  const std::string kl = gray ? "P0" : "P2", kr = gray ? "P1" : "P3";
  for (const std::string& k : {kl, kr})
    if (!P.count(k)) return fail("missing " + k + " line (needed for the " + std::string(gray ? "gray" : "colour") + " cameras)");
  const auto& L = P[kl];
  const auto& R = P[kr];
  StereoCalibration c;
  c.rectified = true;
  auto intr = [](const std::array<double, 12>& m) {
    CameraIntrinsics ci;
    ci.fx = m[0];
    ci.cx = m[2];
    ci.fy = m[5];
    ci.cy = m[6];
    return ci;
  };
  c.left = intr(L);
  c.right = intr(R);
  auto structural = [](const std::array<double, 12>& m) {
    return m[1] == 0 && m[4] == 0 && m[8] == 0 && m[9] == 0 && m[10] == 1;
  };
  if (!structural(L) || !structural(R))
    return fail(kl + "/" + kr + " are not rectified pinhole projections ([fx 0 cx tx; 0 fy cy ty; 0 0 1 tz])");
  if (!(c.left.fx > 0)) return fail(kl + ": non-positive focal length " + std::to_string(c.left.fx));
  if (std::abs(c.left.fx - c.right.fx) > 1e-6 * c.left.fx || std::abs(c.left.fy - c.right.fy) > 1e-6 * c.left.fy ||
      std::abs(c.left.cx - c.right.cx) > 1e-6 * c.left.fx || std::abs(c.left.cy - c.right.cy) > 1e-6 * c.left.fy)
    return fail(kl + " and " + kr + " have different intrinsics; not a rectified pair");
  const double baseline = (L[3] - R[3]) / c.left.fx;
  if (!std::isfinite(baseline) || !(baseline > 0))
    return fail("baseline (" + kl + "[0][3] - " + kr + "[0][3]) / fx = " + std::to_string(baseline) +
                " m must be positive");
  c.right = c.left;
  c.T_left_right = SE3::Identity();
  c.T_left_right.translation() = Eigen::Vector3d(baseline, 0, 0);
  if (Status s = c.check(false); !s) return fail(s.message());
  return c;
}

Result<StereoCalibration> loadKittiCalib(const std::string& path, bool gray) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{path + ": cannot read KITTI calibration (" + text.message() + ")"};
  return parseKittiCalib(*text, path, gray);
}

}  // namespace dymslam
