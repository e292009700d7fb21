#include "dymslam/output/run_writer.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/kitti.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {

Result<std::unique_ptr<LineFile>> LineFile::open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Error{"cannot write '" + path + "': " + std::strerror(errno)};
  return std::unique_ptr<LineFile>(new LineFile(f, path));
}

LineFile::~LineFile() {
  if (f_) std::fclose(f_);
}

Status LineFile::append(const std::string& line) {
  if (std::fputs(line.c_str(), f_) < 0 || std::fputc('\n', f_) == EOF || std::fflush(f_) != 0)
    return Error{"cannot write '" + path_ + "': " + std::strerror(errno)};
  return Status::Ok();
}

namespace {

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Removes the files an earlier run left in `dir` that this run may not write again (an
// object id it does not find, a frame it does not reach): the per-object and per-frame
// outputs and the reports. Only names of the run's own outputs are touched.
Status clearEarlierOutputs(const std::string& dir, int* removed) {
  namespace fs = std::filesystem;
  std::error_code ec;     // queries (a missing path is not a failure)
  std::error_code fail;   // removals
  auto drop = [&](const fs::path& p) {
    if (!fs::is_regular_file(p, ec)) return;
    std::error_code e;
    if (fs::remove(p, e)) ++*removed;
    else if (e) fail = e;
  };
  for (const char* name : {"static_map.ply", "feature_labels.txt", "summary.json", "timing.json", "capture.json", "capture_frames.txt"})
    drop(fs::path(dir) / name);
  auto files_in = [&](const fs::path& sub, const char* ext) {
    if (!fs::is_directory(sub, ec)) return;
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(sub, ec))
      if (e.path().extension() == ext && allDigits(e.path().stem().string())) found.push_back(e.path());
    for (const auto& p : found) drop(p);
  };
  files_in(fs::path(dir) / "masks", ".png");
  files_in(fs::path(dir) / "scene", ".ply");
  const fs::path objects = fs::path(dir) / "objects";
  if (fs::is_directory(objects, ec)) {
    std::vector<fs::path> ids;
    for (const auto& e : fs::directory_iterator(objects, ec))
      if (e.is_directory(ec) && allDigits(e.path().filename().string())) ids.push_back(e.path());
    for (const auto& d : ids) {
      for (const char* name : {"trajectory_tum.txt", "velocity.txt", "prediction.txt"}) drop(d / name);
      drop(d / "model.ply");
      if (fs::is_empty(d, ec)) fs::remove(d, ec);
    }
  }
  if (fail) return Error{"cannot remove the earlier outputs in '" + dir + "': " + fail.message()};
  return Status::Ok();
}

}  // namespace

Status RunWriter::checkApart(const std::string& dir, const std::string& other, const std::string& what) {
  namespace fs = std::filesystem;
  if (dir.empty() || other.empty()) return Status::Ok();
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(dir, ec), ec), b = fs::weakly_canonical(fs::absolute(other, ec), ec);
  if (ec) return Status::Ok();  // (an unresolvable path fails where it is opened)
  const auto within = [](const fs::path& inner, const fs::path& outer) {
    auto i = inner.begin(), o = outer.begin();
    for (; o != outer.end(); ++o, ++i) {
      if (o->empty()) continue;  // a trailing separator
      if (i == inner.end() || *i != *o) return false;
    }
    return true;
  };
  if (within(a, b))
    return Error{"the output directory '" + dir + "' is " + (within(b, a) ? "" : "inside ") + "the " + what + " '" + other +
                 "': choose another (earlier outputs there are removed)"};
  if (within(b, a))
    return Error{"the output directory '" + dir + "' holds the " + what + " '" + other +
                 "': choose another (earlier outputs there are removed)"};
  return Status::Ok();
}

Result<std::unique_ptr<RunWriter>> RunWriter::create(const std::string& dir, int* earlier_removed) {
  if (dir.empty()) return Error{"the output directory is an empty path"};
  Status s = makeDirs(dir);
  if (!s) return Error{s.message()};
  int removed = 0;
  s = clearEarlierOutputs(dir, &removed);
  if (!s) return Error{s.message()};
  if (earlier_removed) *earlier_removed = removed;
  std::unique_ptr<RunWriter> w(new RunWriter(dir));
  auto tum = LineFile::open(dir + "/camera_tum.txt");
  if (!tum) return tum.error();
  auto kitti = LineFile::open(dir + "/camera_kitti.txt");
  if (!kitti) return kitti.error();
  w->tum_ = std::move(tum.value());
  w->kitti_ = std::move(kitti.value());
  return w;
}

Status RunWriter::writeCameraPose(std::uint64_t frame, double timestamp, const SE3& T, bool estimated) {
  (void)frame;
  if (estimated) {
    last_pose_ = T;
    Status s = tum_->append(formatTumLine(timestamp, T));
    if (!s) return s;
  }
  return kitti_->append(formatKittiLine(last_pose_));
}

Status RunWriter::writeObjectPose(int id, double timestamp, const SE3& T) {
  if (id < 1) return Error{"object ids start at 1 (got " + std::to_string(id) + ")"};
  auto it = objects_.find(id);
  if (it == objects_.end()) {
    const std::string d = dir_ + "/objects/" + std::to_string(id);
    Status s = makeDirs(d);
    if (!s) return s;
    ObjectFiles files{nullptr, nullptr, nullptr, ObjectVelocityTracker(velocity_params_)};
    for (auto [name, file] : {std::pair{"trajectory_tum.txt", &files.trajectory}, std::pair{"velocity.txt", &files.velocity},
                              std::pair{"prediction.txt", &files.prediction}}) {
      auto f = LineFile::open(d + "/" + name);
      if (!f) return f.error();
      *file = std::move(f.value());
    }
    it = objects_.emplace(id, std::move(files)).first;
  }
  ObjectFiles& o = it->second;
  Status s = o.trajectory->append(formatTumLine(timestamp, T));
  if (!s) return s;
  const ObjectVelocity v = o.velocity_tracker.add(timestamp, T);
  s = o.velocity->append(formatVelocityLine(timestamp, v));
  if (!s) return s;
  return o.prediction->append(formatPredictionLines(timestamp, v));
}

Status RunWriter::writeFeatureLabels(std::uint64_t frame, const std::vector<LabelledFeature>& features) {
  if (!labels_) {
    auto f = LineFile::open(dir_ + "/feature_labels.txt");
    if (!f) return f.error();
    labels_ = std::move(f.value());
    Status s = labels_->append("# frame track_id u v disparity label (0 static, k object k, -1 unknown)");
    if (!s) return s;
  }
  if (features.empty()) return Status::Ok();
  std::string block;
  block.reserve(features.size() * 32);
  char line[96];
  for (const LabelledFeature& f : features) {
    if (!block.empty()) block += '\n';
    std::snprintf(line, sizeof line, "%llu %ld %.2f %.2f %.2f %d", static_cast<unsigned long long>(frame), f.track_id,
                  f.u, f.v, f.disparity, f.label);
    block += line;
  }
  return labels_->append(block);
}

std::string timingJson(const Profiler& profiler, const RunSummary& summary) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (const auto& [name, st] : profiler.all()) {
    stages[name] = {{"count", st.count},         {"mean_ms", st.mean_ms}, {"median_ms", st.median_ms},
                    {"p95_ms", st.p95_ms},       {"max_ms", st.max_ms},   {"total_ms", st.total_ms}};
  }
  j["mode"] = summary.mode;
  j["frames_processed"] = summary.frames_processed;
  j["frames_dropped"] = summary.frames_dropped;
  j["frames_skipped"] = summary.frames_skipped;
  j["dense_frames_dropped"] = summary.dense_frames_dropped;
  j["wall_s"] = summary.wall_s;
  j["fps"] = summary.wall_s > 0 ? static_cast<double>(summary.frames_processed) / summary.wall_s : 0.0;
  j["stages"] = stages;
  return j.dump(2) + "\n";
}

std::string summaryJson(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["sequence"] = s.sequence;
  j["mode"] = s.mode;
  j["frames"] = s.frames_total;
  j["frames_processed"] = s.frames_processed;
  j["frames_skipped"] = s.frames_skipped;
  j["frames_dropped"] = s.frames_dropped;
  j["dense_frames_dropped"] = s.dense_frames_dropped;
  j["objects"] = s.objects;
  j["tracking_losses"] = s.tracking_losses;
  j["frames_lost"] = s.frames_lost;
  j["maps"] = s.maps;
  j["wall_s"] = s.wall_s;
  j["interrupted"] = s.interrupted;
  return j.dump(2) + "\n";
}

Status RunWriter::writeTiming(const Profiler& profiler, const RunSummary& summary) const {
  return writeFileAtomic(dir_ + "/timing.json", timingJson(profiler, summary));
}

Status RunWriter::writeSummary(const RunSummary& summary) const {
  return writeFileAtomic(dir_ + "/summary.json", summaryJson(summary));
}

void takeSystemCounts(const RunSummary& system, RunSummary* run) {
  run->frames_processed = system.frames_processed;
  run->frames_dropped = system.frames_dropped;
  run->dense_frames_dropped = system.dense_frames_dropped;
  run->tracking_losses = system.tracking_losses;
  run->frames_lost = system.frames_lost;
  run->maps = system.maps;
  run->objects = system.objects;
  run->mode = system.mode;
}

}  // namespace dymslam
