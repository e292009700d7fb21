#include "dymslam/mapping/local_mapper_params.h"

#include <cmath>
#include <string>
#include <vector>

#include "dymslam/core/param_reader.h"

namespace dymslam {
namespace {
constexpr const char* kPrefix = "LocalMapping.";
}  // namespace

Status LocalMapperParams::load(const cv::FileNode& node) {
  ParamReader r(node, "LocalMapping.");
  r.readDouble("min_depth", &min_depth);
  r.readDouble("max_depth", &max_depth);
  r.readDouble("octave_scale", &octave_scale);
  r.readBool("fuse", &fuse);
  r.readDouble("fuse_radius", &fuse_radius);
  r.readInt("fuse_max_hamming", &fuse_max_hamming);
  r.readInt("cull_min_observers", &cull_min_observers);
  r.readInt("cull_after_keyframes", &cull_after_keyframes);
  r.readBool("cull_keyframes", &cull_keyframes);
  r.readDouble("kf_redundant_ratio", &kf_redundant_ratio);
  r.readInt("kf_redundant_observers", &kf_redundant_observers);
  r.readBool("ba", &ba);
  r.readInt("window_size", &window_size);
  r.readInt("ba_iterations", &ba_iterations);
  r.readDouble("ba_time_budget_ms", &ba_time_budget_ms);
  r.readInt("ba_threads", &ba_threads);
  r.readBool("ba_dense_schur", &ba_dense_schur);
  if (!r.errors().empty()) return Error{joinMessages("bad local mapping settings: ", r.errors())};
  return check();
}

Status LocalMapperParams::check() const {
  std::vector<std::string> e;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) e.push_back(std::string(kPrefix) + what);
  };
  auto fin = [](double v) { return std::isfinite(v); };
  need(fin(min_depth) && min_depth > 0, "min_depth must be > 0");
  need(fin(max_depth) && max_depth > min_depth, "max_depth must be > min_depth");
  need(fin(octave_scale) && octave_scale >= 1 && octave_scale <= 4, "octave_scale must be in [1, 4]");
  need(fin(fuse_radius) && fuse_radius > 0 && fuse_radius <= 50, "fuse_radius must be in (0, 50]");
  need(fuse_max_hamming >= 0 && fuse_max_hamming <= 256, "fuse_max_hamming must be in [0, 256]");
  need(cull_min_observers >= 1 && cull_min_observers <= 100, "cull_min_observers must be in [1, 100]");
  need(cull_after_keyframes >= 1 && cull_after_keyframes <= 1000, "cull_after_keyframes must be in [1, 1000]");
  need(fin(kf_redundant_ratio) && kf_redundant_ratio > 0 && kf_redundant_ratio <= 1,
       "kf_redundant_ratio must be in (0, 1]");
  need(kf_redundant_observers >= 1 && kf_redundant_observers <= 100, "kf_redundant_observers must be in [1, 100]");
  need(window_size >= 1 && window_size <= 1000, "window_size must be in [1, 1000] (got " + std::to_string(window_size) + ")");
  need(ba_iterations >= 1 && ba_iterations <= 1000, "ba_iterations must be in [1, 1000]");
  need(fin(ba_time_budget_ms) && ba_time_budget_ms >= 0, "ba_time_budget_ms must be >= 0 (0: no limit)");
  need(ba_threads >= 1 && ba_threads <= 64, "ba_threads must be in [1, 64]");
  if (e.empty()) return Status::Ok();
  return Error{joinMessages("bad local mapping settings: ", e)};
}

BaParams LocalMapperParams::baParams() const {
  BaParams p;
  p.window_size = window_size;
  p.max_iterations = ba_iterations;
  p.time_budget_ms = ba_time_budget_ms;
  p.num_threads = ba_threads;
  p.dense_schur = ba_dense_schur;
  return p;
}

}  // namespace dymslam
