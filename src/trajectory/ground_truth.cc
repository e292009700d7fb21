#include "dymslam/trajectory/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/kitti.h"
#include "dymslam/trajectory/text_lines.h"

namespace dymslam {

namespace fs = std::filesystem;

Result<ObjectTracks> parseObjects(const std::string& text, const std::vector<double>& times,
                                  const std::string& name) {
  ObjectTracks tracks;
  std::vector<double> v;
  Status s = detail::forEachDataLine(text, [&](int line, const std::string& l) -> Status {
    const std::string at = detail::where(name, line);
    if (!detail::parseNumbers(l, &v)) return Error{at + ": not a number in '" + detail::excerpt(l) + "'"};
    if (v.size() != 15)
      return Error{at + ": expected 15 numbers (frame object_id 3x4 visible_pixels), got " +
                   std::to_string(v.size())};
    if (v[0] < 0 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      return Error{at + ": frame and object id must be integers"};
    ObjectObservation o;
    o.frame = static_cast<int>(v[0]);
    if (o.frame >= static_cast<int>(times.size()))
      return Error{at + ": frame " + std::to_string(o.frame) + " has no timestamp (" +
                   std::to_string(times.size()) + " times)"};
    o.t = times[o.frame];
    o.T_world_object = poseFrom3x4(v.data() + 2);
    o.visible_pixels = static_cast<int>(v[14]);
    tracks[static_cast<int>(v[1])].push_back(o);
    return Status::Ok();
  });
  if (!s) return Error{s.message()};
  for (auto& [id, obs] : tracks)
    std::stable_sort(obs.begin(), obs.end(), [](const ObjectObservation& a, const ObjectObservation& b) {
      return a.frame < b.frame;
    });
  return tracks;
}

Result<ObjectTracks> readObjects(const std::string& path, const std::vector<double>& times) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{"cannot read objects file '" + path + "': " + text.message()};
  return parseObjects(*text, times, path);
}

Result<SequenceGroundTruth> loadSequenceGroundTruth(const std::string& dir) {
  const fs::path d(dir);
  const std::string poses = (d / "poses.txt").string();
  const std::string times = (d / "times.txt").string();
  if (!fs::exists(poses)) return Error{"ground truth '" + dir + "' has no poses.txt"};
  if (!fs::exists(times)) return Error{"ground truth '" + dir + "' has no times.txt"};
  SequenceGroundTruth gt;
  Result<Trajectory> cam = readKitti(poses, times);
  if (!cam) return Error{cam.message()};
  gt.camera = std::move(*cam);
  const std::string objects = (d / "objects.txt").string();
  if (fs::exists(objects)) {
    std::vector<double> t(gt.camera.size());
    for (size_t i = 0; i < t.size(); ++i) t[i] = gt.camera[i].t;
    Result<ObjectTracks> obj = readObjects(objects, t);
    if (!obj) return Error{obj.message()};
    gt.objects = std::move(*obj);
  }
  if (fs::is_directory(d / "masks")) gt.masks_dir = (d / "masks").string();
  return gt;
}

}  // namespace dymslam
