#include "dymslam/io/euroc.h"

#include "dymslam/core/text_excerpt.h"

#include <map>
#include <sstream>

#include "dymslam/core/atomic_file.h"
#include "text_util.h"

namespace dymslam {

using namespace io_detail;

namespace {

struct Value {
  std::string text;
  size_t line = 0;
};

// Minimal YAML subset: nested block maps by indentation, scalars and flow
// sequences "[a, b, ...]" (possibly spanning lines), '#' comments.
Result<std::map<std::string, Value>> parseTolerantYaml(const std::string& text, const std::string& path) {
  std::map<std::string, Value> out;
  std::vector<std::pair<int, std::string>> stack;  // (indent, key)
  std::string pending_key, pending;
  size_t pending_line = 0;
  int depth = 0;
  const std::vector<std::string> lines = splitLines(text);
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    std::string line = lines[ln];
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    if (!pending_key.empty()) {
      pending += " " + trim(line);
      for (char ch : line) depth += (ch == '[') - (ch == ']');
      if (depth <= 0) {
        out[pending_key] = {trim(pending), pending_line};
        pending_key.clear();
        pending.clear();
        depth = 0;
      }
      continue;
    }
    const std::string t = trim(line);
    if (t.empty() || startsWith(t, "%YAML") || t == "---" || t == "...") continue;
    int indent = 0;
    while (indent < static_cast<int>(line.size()) && line[indent] == ' ') ++indent;
    const size_t colon = t.find(':');
    if (colon == std::string::npos)
      return Error{path + ": line " + std::to_string(ln + 1) + ": expected 'key: value', got '" + textExcerpt(t) + "'"};
    const std::string key = trim(t.substr(0, colon));
    std::string val = trim(t.substr(colon + 1));
    while (!stack.empty() && stack.back().first >= indent) stack.pop_back();
    std::string full;
    for (const auto& s : stack) full += s.second + ".";
    full += key;
    if (val.empty() || startsWith(val, "!!")) {
      stack.emplace_back(indent, key);
      continue;
    }
    if (val.size() >= 2 && (val.front() == '"' || val.front() == '\'') && val.back() == val.front())
      val = val.substr(1, val.size() - 2);
    depth = 0;
    for (char ch : val) depth += (ch == '[') - (ch == ']');
    if (depth > 0) {
      pending_key = full;
      pending = val;
      pending_line = ln + 1;
      continue;
    }
    depth = 0;
    out[full] = {val, ln + 1};
  }
  if (!pending_key.empty())
    return Error{path + ": line " + std::to_string(pending_line) + ": unterminated '[' list for " + pending_key};
  return out;
}

}  // namespace

Result<EurocCamera> parseEurocSensor(const std::string& text, const std::string& path) {
  auto parsed = parseTolerantYaml(text, path);
  if (!parsed) return parsed.error();
  const auto& kv = *parsed;
  std::vector<std::string> errors;
  auto list = [&](const std::string& key, std::vector<size_t> sizes) -> std::vector<double> {
    auto it = kv.find(key);
    if (it == kv.end()) {
      errors.push_back(key + ": missing");
      return {};
    }
    std::string s = trim(it->second.text);
    if (s.size() < 2 || s.front() != '[' || s.back() != ']') {
      errors.push_back(key + " (line " + std::to_string(it->second.line) + "): expected a [..] list");
      return {};
    }
    std::vector<double> v;
    for (const std::string& tok : split(s.substr(1, s.size() - 2), ',')) {
      if (trim(tok).empty()) continue;
      auto d = parseDouble(tok);
      if (!d) {
        errors.push_back(key + " (line " + std::to_string(it->second.line) + "): '" + textExcerpt(trim(tok)) + "' is not a number");
        return {};
      }
      v.push_back(*d);
    }
    bool size_ok = false;
    for (size_t n : sizes) size_ok |= (v.size() == n);
    if (!size_ok) {
      std::string want;
      for (size_t n : sizes) want += (want.empty() ? "" : " or ") + std::to_string(n);
      errors.push_back(key + " (line " + std::to_string(it->second.line) + "): expected " + want + " values, got " +
                       std::to_string(v.size()));
      return {};
    }
    return v;
  };
  auto str = [&](const std::string& key) -> std::string {
    auto it = kv.find(key);
    return it == kv.end() ? std::string() : toLower(trim(it->second.text));
  };

  EurocCamera cam;
  const std::string model = str("camera_model");
  if (!model.empty() && model != "pinhole") errors.push_back("camera_model: '" + textExcerpt(model) + "' is not supported (pinhole only)");
  const std::string dmodel = str("distortion_model");
  if (!dmodel.empty() && dmodel != "radial-tangential" && dmodel != "radtan" && dmodel != "plumb_bob")
    errors.push_back("distortion_model: '" + textExcerpt(dmodel) + "' is not supported (radial-tangential only)");
  const auto in = list("intrinsics", {4});
  const auto dist = list("distortion_coefficients", {4, 5});
  const auto res = list("resolution", {2});
  const auto data = list("T_BS.data", {16});
  for (const char* k : {"T_BS.rows", "T_BS.cols"}) {
    auto it = kv.find(k);
    if (it != kv.end() && parseInt(it->second.text).value_or(0) != 4) errors.push_back(std::string(k) + ": must be 4");
  }
  if (in.size() == 4) {
    cam.intrinsics.fx = in[0];
    cam.intrinsics.fy = in[1];
    cam.intrinsics.cx = in[2];
    cam.intrinsics.cy = in[3];
  }
  cam.intrinsics.dist = dist;
  if (res.size() == 2) {
    if (res[0] <= 0 || res[1] <= 0 || res[0] != static_cast<int>(res[0]) || res[1] != static_cast<int>(res[1]))
      errors.push_back("resolution: must be two positive integers");
    cam.intrinsics.width = static_cast<int>(res[0]);
    cam.intrinsics.height = static_cast<int>(res[1]);
  }
  if (data.size() == 16) {
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = data[i];
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    const double e = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (e > 1e-3 || R.determinant() < 0)
      errors.push_back("T_BS: rotation is not orthonormal (|R^T R - I| = " + std::to_string(e) + ")");
    else if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      errors.push_back("T_BS: last row must be 0 0 0 1");
    cam.T_BS.linear() = nearestRotation(R);
    cam.T_BS.translation() = M.block<3, 1>(0, 3);
  }
  if (!errors.empty()) {
    std::ostringstream ss;
    ss << path << ": bad EuRoC sensor file:";
    for (const auto& e : errors) ss << "\n  " << e;
    return Error{ss.str()};
  }
  if (Status s = cam.intrinsics.check("camera", true); !s) return Error{path + ": " + s.message()};
  return cam;
}

Result<EurocCamera> loadEurocSensor(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{path + ": cannot read EuRoC sensor file (" + text.message() + ")"};
  return parseEurocSensor(*text, path);
}

Result<StereoCalibration> loadEurocCalibration(const std::string& cam0_yaml, const std::string& cam1_yaml) {
  auto c0 = loadEurocSensor(cam0_yaml);
  if (!c0) return c0.error();
  auto c1 = loadEurocSensor(cam1_yaml);
  if (!c1) return c1.error();
  StereoCalibration c;
  c.left = c0->intrinsics;
  c.right = c1->intrinsics;
  c.T_left_right = c0->T_BS.inverse() * c1->T_BS;
  c.rectified = false;
  if (Status s = c.check(true); !s) return Error{cam0_yaml + " + " + cam1_yaml + ": " + s.message()};
  return c;
}

Result<std::vector<EurocImageEntry>> parseEurocCsv(const std::string& text, const std::string& path) {
  std::vector<EurocImageEntry> out;
  const std::vector<std::string> lines = splitLines(text);
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    const std::string t = trim(lines[ln]);
    if (t.empty() || t[0] == '#') continue;
    const auto parts = split(t, ',');
    const std::string where = path + ": line " + std::to_string(ln + 1) + ": ";
    if (parts.size() < 2) return Error{where + "expected '<timestamp ns>,<filename>', got '" + textExcerpt(t) + "'"};
    auto ns = parseInt(parts[0]);
    if (!ns || *ns < 0) return Error{where + "'" + textExcerpt(trim(parts[0])) + "' is not a timestamp in nanoseconds"};
    EurocImageEntry e{*ns, trim(parts[1]), ln + 1};
    if (e.filename.empty()) return Error{where + "empty file name"};
    if (!out.empty() && e.timestamp_ns <= out.back().timestamp_ns)
      return Error{where + "timestamp " + std::to_string(e.timestamp_ns) + " does not increase (previous " +
                   std::to_string(out.back().timestamp_ns) + " on line " + std::to_string(out.back().line) + ")"};
    out.push_back(e);
  }
  return out;
}

Result<std::vector<EurocImageEntry>> loadEurocCsv(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{path + ": cannot read EuRoC image list (" + text.message() + ")"};
  return parseEurocCsv(*text, path);
}

}  // namespace dymslam
