#include "dymslam/eval/run_output.h"

#include <cstdio>
#include <filesystem>

#include "dymslam/trajectory/tum.h"

namespace dymslam {

namespace fs = std::filesystem;

std::string maskPath(const std::string& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return (fs::path(dir) / name).string();
}

Result<RunOutput> loadRunOutput(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) return Error{"run output directory '" + dir + "' does not exist"};
  const std::string cam = (d / "camera_tum.txt").string();
  if (!fs::exists(cam)) return Error{"run output '" + dir + "' has no camera_tum.txt"};
  RunOutput run;
  Result<Trajectory> t = readTum(cam);
  if (!t) return Error{t.message()};
  if (t->empty()) return Error{"'" + cam + "' has no poses"};
  run.camera = std::move(*t);
  std::error_code ec;
  if (fs::is_directory(d / "objects")) {
    for (const auto& entry : fs::directory_iterator(d / "objects", ec)) {
      if (!entry.is_directory()) continue;
      const std::string name = entry.path().filename().string();
      char* end = nullptr;
      const long id = std::strtol(name.c_str(), &end, 10);
      if (name.empty() || *end != '\0' || id < 1)
        return Error{"'" + entry.path().string() + "': object directory name must be an id >= 1"};
      if (fs::exists(entry.path() / "model.ply"))
        run.object_models[static_cast<int>(id)] = (entry.path() / "model.ply").string();
      const fs::path f = entry.path() / "trajectory_tum.txt";
      if (!fs::exists(f)) continue;
      Result<Trajectory> ot = readTum(f.string());
      if (!ot) return Error{ot.message()};
      run.objects[static_cast<int>(id)] = std::move(*ot);
    }
    if (ec) return Error{"cannot list '" + (d / "objects").string() + "': " + ec.message()};
  }
  if (fs::is_directory(d / "masks")) run.masks_dir = (d / "masks").string();
  if (fs::exists(d / "static_map.ply")) run.static_map_ply = (d / "static_map.ply").string();
  if (fs::exists(d / "feature_labels.txt")) run.feature_labels = (d / "feature_labels.txt").string();
  return run;
}

}  // namespace dymslam
