#include "dymslam/eval/run_output.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>

#include "dymslam/core/atomic_file.h"

#include "dymslam/trajectory/text_lines.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {

namespace fs = std::filesystem;

namespace {

// The numbers of each data line ("nan" allowed, infinities not); `count` per line.
Status forEachRow(const std::string& text, const std::string& name, std::size_t count, const char* what,
                  const std::function<void(const std::vector<double>&)>& fn) {
  std::vector<double> v;
  return detail::forEachDataLine(text, [&](int n, const std::string& line) -> Status {
    if (!detail::parseNumbers(line, &v, "", true))
      return Error{detail::where(name, n) + ": not numbers: '" + detail::excerpt(line) + "'"};
    if (v.size() != count)
      return Error{detail::where(name, n) + ": expected " + std::to_string(count) + " numbers (" + what + "), got " +
                   std::to_string(v.size())};
    if (!std::isfinite(v[0])) return Error{detail::where(name, n) + ": the time is not a number"};
    fn(v);
    return Status::Ok();
  });
}

}  // namespace

Result<std::vector<VelocityRow>> parseVelocity(const std::string& text, const std::string& name) {
  std::vector<VelocityRow> rows;
  Status s = forEachRow(text, name, 9, "t vx vy vz wx wy wz sigma_v sigma_w", [&](const std::vector<double>& v) {
    rows.push_back({v[0], {v[1], v[2], v[3]}, {v[4], v[5], v[6]}, v[7], v[8]});
  });
  if (!s) return Error{s.message()};
  return rows;
}

Result<std::vector<PredictionRow>> parsePrediction(const std::string& text, const std::string& name) {
  std::vector<PredictionRow> rows;
  Status s = forEachRow(text, name, 5, "t t_ahead x y z",
                        [&](const std::vector<double>& v) { rows.push_back({v[0], v[1], {v[2], v[3], v[4]}}); });
  if (!s) return Error{s.message()};
  return rows;
}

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
      errno = 0;
      const long id = std::strtol(name.c_str(), &end, 10);
      // (an id past int's range would wrap to another, or to -1)
      if (name.empty() || *end != '\0' || errno == ERANGE || id < 1 || id > std::numeric_limits<int>::max())
        return Error{"'" + entry.path().string() + "': object directory name must be an id in [1, " +
                     std::to_string(std::numeric_limits<int>::max()) + "]"};
      if (fs::exists(entry.path() / "model.ply"))
        run.object_models[static_cast<int>(id)] = (entry.path() / "model.ply").string();
      for (const char* name : {"velocity.txt", "prediction.txt"}) {
        const fs::path p = entry.path() / name;
        if (!fs::exists(p)) continue;
        Result<std::string> text = readFile(p.string());
        if (!text) return Error{"cannot read '" + p.string() + "': " + text.message()};
        if (name[0] == 'v') {
          auto rows = parseVelocity(*text, p.string());
          if (!rows) return Error{rows.message()};
          run.velocities[static_cast<int>(id)] = std::move(*rows);
        } else {
          auto rows = parsePrediction(*text, p.string());
          if (!rows) return Error{rows.message()};
          run.predictions[static_cast<int>(id)] = std::move(*rows);
        }
      }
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
