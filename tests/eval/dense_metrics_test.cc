// Dense metrics on crafted ground truth with known answers: the static-map ghost /
// consistency wrapper on a synthetic plane sequence, object-model coverage on a cube,
// the GT object surface builder, and PLY read failures.
#include "dymslam/eval/dense_metrics.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "dymslam/core/atomic_file.h"
#include "dymslam/core/ply_io.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

constexpr double kFx = 350.0, kCx = 335.5, kCy = 187.5, kBase = 0.12;
constexpr int kW = 672, kH = 376;

std::string tempDir() {
  std::string tmpl = (fs::temp_directory_path() / "dymslam_densemetrics_XXXXXX").string();
  EXPECT_NE(mkdtemp(tmpl.data()), nullptr);
  return tmpl;
}

std::string name(int f) {
  char b[32];
  std::snprintf(b, sizeof(b), "%06d.png", f);
  return b;
}

// GT of a camera translating along x in front of a plane z = 4 m: frames 0, 10, 20
// (the others missing). Mask: object 1 at u in [560, 640), ambiguous (255) at u in [120, 160).
class PlaneGt : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tempDir();
    ASSERT_TRUE(makeDirs(dir_ + "/depth").ok());
    ASSERT_TRUE(makeDirs(dir_ + "/masks").ok());
    char p[256], q[256];
    std::snprintf(p, sizeof(p), "%g 0 %g 0 0 %g %g 0 0 0 1 0", kFx, kCx, kFx, kCy);
    std::snprintf(q, sizeof(q), "%g 0 %g %g 0 %g %g 0 0 0 1 0", kFx, kCx, -kFx * kBase, kFx, kCy);
    ASSERT_TRUE(writeFileAtomic(dir_ + "/calib.txt",
                                std::string("P0: ") + p + "\nP1: " + q + "\nP2: " + p + "\nP3: " + q + "\n")
                    .ok());
    for (int f = 0; f <= 20; ++f) {
      StampedPose s;
      s.t = f / 15.0;
      s.T.translation().x() = 0.01 * f;
      cam_.push_back(s);
      if (f % 10) continue;
      cv::Mat depth(kH, kW, CV_16U, cv::Scalar(4000)), mask(kH, kW, CV_8U, cv::Scalar(0));
      mask.colRange(560, 640).setTo(1);
      mask.colRange(120, 160).setTo(255);
      ASSERT_TRUE(cv::imwrite(dir_ + "/depth/" + name(f), depth));
      ASSERT_TRUE(cv::imwrite(dir_ + "/masks/" + name(f), mask));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // n points at depth z (world), x in [x0, x1], y in [-0.5, 0.5].
  static void add(std::vector<Eigen::Vector3f>* pts, int n, double x0, double x1, double z) {
    for (int i = 0; i < n; ++i) {
      const double a = n > 1 ? double(i) / (n - 1) : 0.5;
      pts->emplace_back(x0 + a * (x1 - x0), -0.5 + std::fmod(0.37 * i, 1.0), z);
    }
  }

  std::string dir_;
  Trajectory cam_;
};

TEST_F(PlaneGt, GhostAndConsistentShares) {
  Result<StereoRig> rig = loadGtDenseRig(dir_);
  ASSERT_TRUE(rig.ok()) << rig.message();
  EXPECT_NEAR(rig->bf(), kFx * kBase, 1e-9);
  EXPECT_EQ(rig->width, kW);
  ASSERT_TRUE(hasGtDense(dir_));

  std::vector<Eigen::Vector3f> pts;
  add(&pts, 100, -1.0, 1.0, 4.0);   // on the surface: consistent
  add(&pts, 50, -0.8, 0.8, 3.0);    // disparity 14 > 10.5 + 1: ghosts
  add(&pts, 30, -1.0, 1.0, 6.0);    // behind the surface (7 px): neither
  add(&pts, 20, 3.0, 3.05, 4.0);    // on object 1's pixels: evaluated, not static
  add(&pts, 10, -2.1, -2.05, 4.0);  // on ambiguous pixels only: not evaluated
  add(&pts, 5, -0.5, 0.5, -1.0);    // behind the camera
  GtDenseFrames frames(dir_, *rig);
  Result<StaticMapEval> e = evaluateStaticMapAgainstGt(pts, cam_, &frames, 10, 1.0);
  ASSERT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(e->frames, 3);
  const GhostStats& s = e->stats;
  EXPECT_EQ(s.points, 215u);
  EXPECT_EQ(s.evaluated, 200u);
  EXPECT_EQ(s.ghosts, 50u);
  EXPECT_EQ(s.evaluated_static, 180u);
  EXPECT_EQ(s.consistent, 100u);
  EXPECT_NEAR(s.ghost_share(), 0.25, 1e-12);
  EXPECT_NEAR(s.consistent_share(), 100.0 / 180.0, 1e-12);

  // A 4 px tolerance: the 6 m points (3.5 px behind) become consistent, the 3 m ones (3.5 px
  // in front) too, and no point is a ghost.
  Result<StaticMapEval> e2 = evaluateStaticMapAgainstGt(pts, cam_, &frames, 10, 4.0);
  ASSERT_TRUE(e2.ok());
  EXPECT_EQ(e2->stats.ghosts, 0u);
  EXPECT_EQ(e2->stats.consistent, 180u);
  // Every 20th frame: frames 0 and 20 only.
  Result<StaticMapEval> e3 = evaluateStaticMapAgainstGt(pts, cam_, &frames, 20, 1.0);
  ASSERT_TRUE(e3.ok());
  EXPECT_EQ(e3->frames, 2);
}

TEST_F(PlaneGt, UnreadableDepthIsAnErrorNamingTheFile) {
  Result<StereoRig> rig = loadGtDenseRig(dir_);
  ASSERT_TRUE(rig.ok());
  ASSERT_TRUE(writeFileAtomic(dir_ + "/depth/" + name(10), "not a png").ok());
  GtDenseFrames frames(dir_, *rig);
  Result<StaticMapEval> e = evaluateStaticMapAgainstGt({Eigen::Vector3f(0, 0, 4)}, cam_, &frames, 10, 1.0);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find(name(10)), std::string::npos) << e.message();
}

TEST_F(PlaneGt, ObjectSurfaceInTheObjectFrame) {
  Result<StereoRig> rig = loadGtDenseRig(dir_);
  ASSERT_TRUE(rig.ok());
  SE3 T_wo = SE3::Identity();
  T_wo.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_wo.translation() << 1.0, 0.0, 4.0;
  std::vector<ObjectObservation> obs;
  for (int f : {0, 5, 10}) obs.push_back({f, f / 15.0, T_wo, 1000});  // frame 5 has no depth
  GtDenseFrames frames(dir_, *rig);
  Result<std::vector<Eigen::Vector3f>> s = gtObjectSamples(obs, 1, cam_, &frames, 5, 0.01);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_FALSE(s->empty());
  // Every sample lies on the plane z = 4 (world) and within object 1's image columns.
  for (const auto& p : *s) {
    const Eigen::Vector3d w = T_wo * p.cast<double>();
    EXPECT_NEAR(w.z(), 4.0, 1e-3);
    const double u = kFx * w.x() / 4.0 + kCx;  // frame 0 or 10 (x shift 0 or 0.1 m)
    EXPECT_GT(u, 558.0);
    EXPECT_LT(u, 650.0);
  }
  // 80 columns x 376 rows of ~1.14 cm pixels, two views 8.75 px apart: roughly the
  // union of two 0.91 m x 4.3 m strips at 1 cm voxels.
  EXPECT_GT(s->size(), 20000u);
  EXPECT_LT(s->size(), 60000u);
  // Another id has no pixels.
  Result<std::vector<Eigen::Vector3f>> none = gtObjectSamples(obs, 2, cam_, &frames, 5, 0.01);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

// Surface samples of an axis-aligned cube of side `side` centred at 0, spacing `step`.
std::vector<Eigen::Vector3f> cubeSurface(double side, double step) {
  std::vector<Eigen::Vector3f> out;
  const int n = static_cast<int>(std::lround(side / step));
  const double h = side / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (double sgn : {-1.0, 1.0})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Eigen::Vector3d p;
          p[axis] = sgn * h;
          p[(axis + 1) % 3] = -h + (i + 0.5) * step;
          p[(axis + 2) % 3] = -h + (j + 0.5) * step;
          out.push_back(p.cast<float>());
        }
  return out;
}

TEST(ModelCoverage, HalfACube) {
  const std::vector<Eigen::Vector3f> gt = cubeSurface(0.5, 0.01);
  std::vector<Eigen::Vector3f> half;
  for (const auto& p : gt)
    if (p.x() < 0) half.push_back(p);
  const double r = 0.025;
  const CoverageStats c = modelCoverage(gt, half, r);
  EXPECT_EQ(c.gt_samples, gt.size());
  EXPECT_EQ(c.model_points, half.size());
  // Half of the cube, plus the samples x = 0.5 and 1.5 cm on the four side faces next to
  // the cut (2.5 cm is 3 cm from the nearest model point): 0.5 + 4 * 2 * 50 / 15000.
  EXPECT_NEAR(c.completeness(), 0.5 + 400.0 / 15000, 1e-12);
  EXPECT_NEAR(c.accuracy(), 1.0, 1e-12);
  std::size_t brute = 0;
  for (const auto& p : gt) {
    bool near = false;
    for (const auto& q : half) near = near || (p - q).norm() <= r;
    brute += near;
  }
  EXPECT_EQ(c.gt_covered, brute);

  // Outliers 10 cm outside the -x face: one per four model points.
  std::vector<Eigen::Vector3f> noisy = half;
  const std::size_t n = half.size() / 4;
  for (std::size_t i = 0; i < n; ++i)
    noisy.push_back(half[i] - Eigen::Vector3f(0.1f + 0.25f + half[i].x(), 0, 0));
  const CoverageStats d = modelCoverage(gt, noisy, r);
  EXPECT_NEAR(d.accuracy(), double(half.size()) / noisy.size(), 1e-12);
  EXPECT_NEAR(d.completeness(), c.completeness(), 1e-12);

  const CoverageStats empty = modelCoverage(gt, {}, 0.03);
  EXPECT_EQ(empty.gt_covered, 0u);
  EXPECT_EQ(empty.completeness(), 0.0);
}

TEST(PointGrid, RadiusIsExactAcrossCells) {
  const PointGrid g({Eigen::Vector3f(0.029f, 0, 0), Eigen::Vector3f(-1, -1, -1)}, 0.03);
  EXPECT_TRUE(g.hasNeighbour(Eigen::Vector3f(0.0f, 0, 0)));      // 2.9 cm, other cell
  EXPECT_FALSE(g.hasNeighbour(Eigen::Vector3f(-0.002f, 0, 0)));  // 3.1 cm
  EXPECT_TRUE(g.hasNeighbour(Eigen::Vector3f(-1.0f, -1.02f, -1.01f)));
  EXPECT_FALSE(g.hasNeighbour(Eigen::Vector3f(5, 5, 5)));
}

TEST(VoxelDownsample, OnePointPerVoxelAtTheCentroid) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(0.001f * i + 0.0005f, 0.005f, -0.005f);  // x in [0, 5 cm)
  const std::vector<Eigen::Vector3f> v = voxelDownsample(pts, 0.01);
  ASSERT_EQ(v.size(), 5u);
  EXPECT_NEAR(v[0].x(), 0.005, 1e-5);
  EXPECT_NEAR(v[4].x(), 0.045, 1e-5);
  EXPECT_NEAR(v[2].z(), -0.005, 1e-6);
}

TEST(PlyRead, FailuresNameTheFile) {
  const std::string dir = tempDir();
  const std::string bad = dir + "/bad.ply", trunc = dir + "/trunc.ply";
  ASSERT_TRUE(writeFileAtomic(bad, "hello\n").ok());
  Result<ColoredCloud> a = readPly(bad);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find(bad), std::string::npos);
  ColoredCloud c;
  c.xyz = {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(4, 5, 6)};
  c.rgb = {{1, 2, 3}, {4, 5, 6}};
  ASSERT_TRUE(writePly(trunc, c).ok());
  Result<ColoredCloud> ok = readPly(trunc);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->size(), 2u);
  fs::resize_file(trunc, fs::file_size(trunc) - 5);
  Result<ColoredCloud> b = readPly(trunc);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("truncated"), std::string::npos) << b.message();
  EXPECT_FALSE(readPly(dir + "/missing.ply").ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dymslam
