#include "dymslam/system/system.h"

#include <filesystem>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/param_reader.h"

namespace dymslam {

Status SystemParams::load(const cv::FileNode& root) {
  std::vector<std::string> errors;
  const ParamKeyLog log;  // the keys the modules read, for the check of unknown keys below
  ParamReader r(root, "System.");
  int capacity = static_cast<int>(queue_capacity);
  r.readInt("queue_capacity", &capacity);
  if (capacity < 1) r.fail("queue_capacity", "must be >= 1");
  else queue_capacity = static_cast<std::size_t>(capacity);
  r.readBool("local_mapping", &local_mapping);
  r.readBool("wait_for_labels", &wait_for_labels);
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
  if (scene_every_frames < 0) r.fail("scene_every_frames", "must be >= 0");
  errors = r.errors();
  for (Status s : {tracker.load(root), mapping.load(root), segmenter.load(root), dense_params.load(root)})
    if (!s) errors.push_back(s.message());
  // keys in the modules' sections that none of them reads (other sections, e.g. Camera., are
  // for the calibration readers)
  for (const std::string& k :
       unknownKeys(root, {"System.", "Tracker.", "LocalMapping.", "Segmentation.", "Dense."}, log.keys()))
    errors.push_back(k + " is not a setting (misspelt?)");
  if (!errors.empty()) return Error{joinMessages("", errors)};
  return check();
}

Status SystemParams::check() const {
  if (queue_capacity < 1) return Error{"System.queue_capacity must be >= 1"};
  if (mapping_min_frames < 1) return Error{"System.mapping_min_frames must be >= 1"};
  for (Status s : {tracker.check(), mapping.check(), segmenter.check(), dense_params.check()})
    if (!s) return s;
  return Status::Ok();
}

Result<SystemParams> loadSystemParams(const std::string& yaml_path) {
  SystemParams p;
  if (yaml_path.empty()) return p;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(yaml_path, ec))
    return Error{"settings file '" + yaml_path + "' does not exist"};
  cv::FileStorage fs;
  try {
    if (!fs.open(yaml_path, cv::FileStorage::READ))
      return Error{"cannot open settings file '" + yaml_path + "'"};
  } catch (const cv::Exception& e) {
    return Error{"settings file '" + yaml_path + "' is not valid YAML: " + e.what()};
  }
  Status s = p.load(fs.root());
  if (!s) return Error{"settings file '" + yaml_path + "': " + s.message()};
  return p;
}

}  // namespace dymslam
