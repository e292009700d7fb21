// Dense-stage benchmark on a dev_* sequence (GT poses, SGBM depth, GT/simulated labels):
//   dense_benchmark <sequence_dir> [--every N] [--frames N] [--out DIR]
// Prints per keyframe: dense matching, SLIC, label assignment, fusion (ms); then the map size,
// SGBM accuracy, ghosts/consistency and mask IoU with/without the projected-mask rule.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

#include "dev_measure.h"
#include "dymslam/dense/scene_export.h"

using namespace dymslam;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <sequence_dir> [--every N] [--frames N] [--out DIR] [--set name=value]...\n", argv[0]);
    return 2;
  }
  cv::setNumThreads(1);
  test::DevOptions opts;
  std::string out_dir, overrides = "%YAML:1.0\n";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--every") opts.keyframe_every = std::atoi(argv[i + 1]);
    else if (a == "--frames") opts.max_frames = std::atoi(argv[i + 1]);
    else if (a == "--out") out_dir = argv[i + 1];
    else if (a == "--set") {  // --set name=value  (a Dense.<name> settings key)
      std::string kv = argv[i + 1];
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "--set needs name=value\n");
        return 2;
      }
      overrides += "Dense." + kv.substr(0, eq) + ": " + kv.substr(eq + 1) + "\n";
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  DenseParams params;
  {
    cv::FileStorage fs(overrides, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const Status s = params.load(fs.root());
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return 2;
    }
  }
  test::DevMeasurement m;
  std::string err;
  if (!test::measureDevSequence(argv[1], params, opts, &m, &err)) {
    std::fprintf(stderr, "error: %s\n", err.c_str());
    return 1;
  }
  std::printf("%6s %9s %8s %9s %9s %8s %8s %8s %8s %8s\n", "frame", "dense_ms", "slic_ms", "label_ms", "fusion_ms",
              "carve", "integr", "objects", "d<=1px", "density");
  double sd = 0, ss = 0, sl = 0, sf = 0, sc = 0, si = 0, so = 0;
  for (const auto& k : m.keyframes) {
    std::printf("%6d %9.1f %8.1f %9.2f %9.1f %8.1f %8.1f %8.1f %8.3f %8.3f\n", k.frame, k.dense_ms, k.slic_ms,
                k.label_ms, k.fusion_ms, k.carve_ms, k.integrate_ms, k.objects_ms, k.disp_share1, k.disp_density);
    sd += k.dense_ms, ss += k.slic_ms, sl += k.label_ms, sf += k.fusion_ms;
    sc += k.carve_ms, si += k.integrate_ms, so += k.objects_ms;
  }
  const double n = m.keyframes.size();
  std::printf("mean   %9.1f %8.1f %9.2f %9.1f %8.1f %8.1f %8.1f   (%d keyframes, 672x376, 1 OpenCV thread)\n", sd / n,
              ss / n, sl / n, sf / n, sc / n, si / n, so / n, int(n));
  std::printf("non-keyframe labels (colour SLIC + vote): %.1f ms\n", m.nonkf_label_ms);
  std::printf("SGBM vs GT: %.1f %% of estimated pixels within 1 px, density %.1f %%\n", 100 * m.disp_share1,
              100 * m.disp_density);
  std::printf("static map: %zu points exported (%.2f MB as PLY), %zu voxels (%.2f MB in memory)\n", m.map_points,
              m.map_ply_mb, m.map_voxels, m.map_memory_mb);
  std::printf("ghosts: %zu of %zu evaluated points (%.2f %%); consistent within 1 px: %.1f %% of points, %.1f %% of landings\n",
              m.ghosts.ghosts, m.ghosts.evaluated, 100 * m.ghosts.ghost_share(), 100 * m.ghosts.consistent_share(),
              100 * m.ghosts.consistent_landing_share());
  for (const auto& [id, v] : m.iou_with_rule)
    std::printf("object %d: mask IoU %.3f with projected-mask rule, %.3f without; model %zu points\n", id, v,
                m.iou_without_rule[id], m.model_points[id]);
  std::printf("superpixels reverted by the rule: %d\n", m.rule_reverted);
  if (!out_dir.empty()) {
    Status s = writePly(out_dir + "/static_map.ply", m.static_map);
    if (!s.ok()) std::fprintf(stderr, "%s\n", s.message().c_str());
    for (const auto& [id, c] : m.models) {
      s = writePly(out_dir + "/object_" + std::to_string(id) + ".ply", c);
      if (!s.ok()) std::fprintf(stderr, "%s\n", s.message().c_str());
    }
  }
  return 0;
}
