// Measurement on dev_corridor with ground-truth labels (skipped when the data is absent).
#include <gtest/gtest.h>

#include "common/shared_data.h"

#include <sys/stat.h>

#include "dev_measure.h"

namespace dymslam {
namespace {

TEST(DevCorridor, StaticMapAndMasksWithGroundTruthLabels) {
  const std::string dir = std::string(DYMSLAM_SHARED_DATA) + "/dev_corridor";
  struct stat st;
  DYMSLAM_SKIP_WITHOUT_DATA(stat((dir + "/poses.txt").c_str(), &st) != 0, "no " << dir);
  test::DevMeasurement m;
  std::string err;
  ASSERT_TRUE(test::measureDevSequence(dir, DenseParams(), test::DevOptions(), &m, &err)) << err;
  std::printf("SGBM within 1 px %.3f density %.3f; map %zu points %.2f MB; ghosts %.4f; consistent %.3f\n",
              m.disp_share1, m.disp_density, m.map_points, m.map_ply_mb, m.ghosts.ghost_share(),
              m.ghosts.consistent_share());
  EXPECT_GT(m.disp_share1, 0.85);  // measured 0.88 on dev_corridor
  EXPECT_GT(m.map_points, 10000u);
  EXPECT_LT(m.ghosts.ghost_share(), 0.02);
  EXPECT_GT(m.ghosts.consistent_share(), 0.9);
  for (const auto& [id, v] : m.iou_with_rule) {
    std::printf("object %d IoU with rule %.3f without %.3f\n", id, v, m.iou_without_rule[id]);
    EXPECT_GT(v, 0.75) << "object " << id;
  }
}

}  // namespace
}  // namespace dymslam
