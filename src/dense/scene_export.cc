#include "dymslam/dense/scene_export.h"

#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "dymslam/core/atomic_file.h"

namespace dymslam {

Status writeMaskPng(const std::string& path, const cv::Mat& labels) {
  if (labels.empty() || labels.channels() != 1) return Error{"mask " + path + ": empty or multi-channel label image"};
  double lo = 0, hi = 0;
  cv::minMaxLoc(labels, &lo, &hi);
  if (lo < 0 || hi > 65535) return Error{"mask " + path + ": label ids must be in [0, 65535]"};
  cv::Mat out;
  labels.convertTo(out, hi < 255 ? CV_8U : CV_16U);
  std::vector<uchar> buf;
  if (!cv::imencode(".png", out, buf)) return Error{"mask " + path + ": PNG encoding failed"};
  Status s = writeFileAtomic(path, std::string(buf.begin(), buf.end()));
  if (!s.ok()) return Error{"mask " + path + ": " + s.message()};
  return Status::Ok();
}

ColoredCloud sceneAt(const ColoredCloud& static_map, const std::map<int, const ColoredCloud*>& object_models,
                     const std::map<int, SE3>& T_world_object) {
  ColoredCloud out = static_map;
  for (const auto& [id, model] : object_models) {
    auto it = T_world_object.find(id);
    if (it == T_world_object.end() || !model) continue;
    out.append(*model, it->second);
  }
  return out;
}

Status writeScenePly(const std::string& path, const ColoredCloud& static_map,
                     const std::map<int, const ColoredCloud*>& object_models, const std::map<int, SE3>& T_world_object) {
  return writePly(path, sceneAt(static_map, object_models, T_world_object));
}

}  // namespace dymslam
