#include "dymslam/system/system.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/param_reader.h"

namespace dymslam {
namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Keys of a section that is not a module's but looks like one (e.g. "Tracking." for
// "Tracker."): within 2 edits of its name or sharing its first 5 letters.
std::vector<std::string> nearMissSections(const cv::FileNode& root, const std::vector<std::string>& sections) {
  std::vector<std::string> out;
  if (!root.isMap()) return out;
  for (const std::string& key : root.keys()) {
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos) continue;
    const std::string sec = key.substr(0, dot);
    if (std::find(sections.begin(), sections.end(), sec) != sections.end()) continue;
    for (const std::string& m : sections)
      if (editDistance(sec, m) <= 2 || (sec.size() >= 5 && m.compare(0, 5, sec, 0, 5) == 0)) {
        out.push_back(key + " is not a setting (section '" + sec + ".', did you mean '" + m + ".'?)");
        break;
      }
  }
  return out;
}

}  // namespace

Status SystemParams::load(const cv::FileNode& root) {
  // (an empty document has no settings: the defaults; any other top level but a map is no
  // settings file)
  if (!root.empty() && !root.isNone() && !root.isMap())
    return Error{"the top level is not a map of 'Key: value' settings"};
  std::vector<std::string> errors;
  const ParamKeyLog log;  // the keys the modules read, for the check of unknown keys below
  ParamReader r(root, "System.");
  int capacity = static_cast<int>(queue_capacity);
  r.readInt("queue_capacity", &capacity);
  if (capacity < 1) r.fail("queue_capacity", "must be >= 1");
  else queue_capacity = static_cast<std::size_t>(capacity);
  r.readBool("local_mapping", &local_mapping);
  r.readBool("wait_for_labels", &wait_for_labels);
  r.readInt("labels_wait_ms", &labels_wait_ms);
  if (labels_wait_ms < 1) r.fail("labels_wait_ms", "must be >= 1");
  r.readBool("map_feedback", &map_feedback);
  r.readInt("mapping_min_frames", &mapping_min_frames);
  if (mapping_min_frames < 1) r.fail("mapping_min_frames", "must be >= 1");
  r.readBool("segmentation", &segmentation);
  r.readBool("dense", &dense);
  r.readInt("save_maps_every_keyframes", &save_maps_every_keyframes);
  if (save_maps_every_keyframes < 0) r.fail("save_maps_every_keyframes", "must be >= 0");
  r.readInt("dense_keyframe_gap", &dense_keyframe_gap);
  if (dense_keyframe_gap < 1) r.fail("dense_keyframe_gap", "must be >= 1");
  r.readInt("dense_nice", &dense_nice);
  if (dense_nice < 0 || dense_nice > 19) r.fail("dense_nice", "must be in [0, 19]");
  r.readInt("scene_every_frames", &scene_every_frames);
  r.readBool("feature_labels", &feature_labels);
  r.readDouble("velocity_window_s", &velocity_window_s);
  if (!(velocity_window_s > 0) || !std::isfinite(velocity_window_s)) r.fail("velocity_window_s", "must be > 0");
  if (scene_every_frames < 0) r.fail("scene_every_frames", "must be >= 0");
  errors = r.errors();
  for (Status s : {tracker.load(root), mapping.load(root), segmenter.load(root), dense_params.load(root)})
    if (!s) errors.push_back(s.message());
  // keys in the modules' sections that none of them reads (other sections, e.g. Camera., are
  // for the calibration readers)
  const std::vector<std::string> sections = {"System", "Tracker", "LocalMapping", "Segmentation", "Dense"};
  std::vector<std::string> prefixes;
  for (const std::string& m : sections) prefixes.push_back(m + ".");
  for (const std::string& k : unknownKeys(root, prefixes, log.keys())) errors.push_back(k + " is not a setting (misspelt?)");
  for (const std::string& e : nearMissSections(root, sections)) errors.push_back(e);
  if (!errors.empty()) return Error{joinMessages("", errors)};
  return check();
}

Status SystemParams::check() const {
  if (queue_capacity < 1) return Error{"System.queue_capacity must be >= 1"};
  if (mapping_min_frames < 1) return Error{"System.mapping_min_frames must be >= 1"};
  if (!(velocity_window_s > 0) || !std::isfinite(velocity_window_s)) return Error{"System.velocity_window_s must be > 0"};
  for (Status s : {tracker.check(), mapping.check(), segmenter.check(), dense_params.check()})
    if (!s) return s;
  return Status::Ok();
}

Result<SystemParams> loadSystemParams(const std::string& yaml_path) {
  SystemParams p;
  if (yaml_path.empty()) return p;
  if (const std::string why = notAFileReason(yaml_path); !why.empty())
    return Error{"settings file '" + yaml_path + "' " + why};
  if (Status s = checkSettingsFile(yaml_path); !s) return Error{"settings file '" + yaml_path + "': " + s.message()};
  cv::FileStorage fs;
  try {
    if (!fs.open(yaml_path, cv::FileStorage::READ))
      return Error{"cannot open settings file '" + yaml_path + "'"};
  } catch (const cv::Exception& e) {
    return Error{"settings file '" + yaml_path + "' is not valid YAML: " + e.what()};
  }
  const cv::FileNode root = fs.root();
  if (root.empty() || root.isNone() || (root.isMap() && root.size() == 0))
    return Error{"settings file '" + yaml_path + "' holds no settings (expected 'Key: value' lines)"};
  Status s = p.load(root);
  if (!s) return Error{"settings file '" + yaml_path + "': " + s.message()};
  return p;
}

}  // namespace dymslam
