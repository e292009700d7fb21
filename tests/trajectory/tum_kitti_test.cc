#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "dymslam/core/atomic_file.h"
#include "dymslam/trajectory/kitti.h"
#include "dymslam/trajectory/tum.h"

namespace dymslam {
namespace {

namespace fs = std::filesystem;

std::string tempDir() {
  std::string tmpl = (fs::temp_directory_path() / "dymslam_traj_XXXXXX").string();
  char* d = mkdtemp(tmpl.data());
  return d ? std::string(d) : std::string();
}

SE3 makePose(double ax, double ay, double az, double tx, double ty, double tz) {
  SE3 T = SE3::Identity();
  T.linear() =
      (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() << tx, ty, tz;
  return T;
}

Trajectory sample() {
  Trajectory t;
  for (int i = 0; i < 5; ++i)
    t.push_back({1403636579.763555527 + 0.05 * i,
                 makePose(0.1 * i, -0.2 * i, 0.3 + i, 1.5 * i, -0.25, 123.456789 * i)});
  return t;
}

void expectSame(const Trajectory& a, const Trajectory& b, double tol_t, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t, b[i].t, tol_t);
    EXPECT_LT((a[i].T.matrix() - b[i].T.matrix()).cwiseAbs().maxCoeff(), tol) << i;
  }
}

TEST(Tum, FormatLine) {
  SE3 T = SE3::Identity();
  T.translation() << 1, 2, 3;
  EXPECT_EQ(formatTumLine(0.5, T), "0.500000000 1 2 3 0 0 0 1");
}

TEST(Tum, RoundTripThroughFile) {
  const std::string dir = tempDir();
  ASSERT_FALSE(dir.empty());
  const Trajectory t = sample();
  ASSERT_TRUE(writeTum(dir + "/sub/a.txt", t).ok());
  Result<Trajectory> r = readTum(dir + "/sub/a.txt");
  ASSERT_TRUE(r.ok()) << r.message();
  expectSame(t, *r, 1e-9 * 2e9 * 1e-9 + 2e-6, 1e-6);
  fs::remove_all(dir);
}

TEST(Tum, SkipsCommentsAndBlankLines) {
  Result<Trajectory> r = parseTum("# header\n\n  \n1 0 0 0 0 0 0 2\n# x\n2 1 1 1 0 0 0 1\n", "x.txt");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_NEAR((r->at(0).T.linear() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);  // normalised
  EXPECT_EQ(r->at(1).t, 2.0);
}

TEST(Tum, MalformedLineReportsFileAndLine) {
  Result<Trajectory> r = parseTum("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", "traj.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("traj.txt:3"), std::string::npos) << r.message();
  Result<Trajectory> r2 = parseTum("1 0 0 x 0 0 0 1\n", "t2.txt");
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.message().find("t2.txt:1"), std::string::npos) << r2.message();
  EXPECT_FALSE(readTum("/nonexistent/file.txt").ok());
}

TEST(Kitti, FormatAndParseRoundTrip) {
  const Trajectory t = sample();
  std::string text;
  for (const auto& p : t) text += formatKittiLine(p.T) + "\n";
  Result<std::vector<SE3>> r = parseKittiPoses(text, "p.txt");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), t.size());
  for (size_t i = 0; i < t.size(); ++i)
    EXPECT_LT(((*r)[i].matrix() - t[i].T.matrix()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Kitti, ReadWithTimesAndMismatch) {
  const std::string dir = tempDir();
  std::vector<SE3> poses = {makePose(0, 0, 0, 0, 0, 0), makePose(0.1, 0, 0, 1, 2, 3)};
  ASSERT_TRUE(writeKitti(dir + "/poses.txt", poses).ok());
  ASSERT_TRUE(writeFileAtomic(dir + "/times.txt", "0.0\n6.666667e-02\n").ok());
  Result<Trajectory> r = readKitti(dir + "/poses.txt", dir + "/times.txt");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_DOUBLE_EQ(r->at(1).t, 6.666667e-02);
  EXPECT_NEAR(r->at(1).T.translation().z(), 3.0, 1e-9);
  Result<Trajectory> nt = readKitti(dir + "/poses.txt");
  ASSERT_TRUE(nt.ok());
  EXPECT_EQ(nt->at(1).t, 1.0);
  ASSERT_TRUE(writeFileAtomic(dir + "/times3.txt", "0\n1\n2\n").ok());
  EXPECT_FALSE(readKitti(dir + "/poses.txt", dir + "/times3.txt").ok());
  ASSERT_TRUE(writeFileAtomic(dir + "/bad.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0\n").ok());
  Result<Trajectory> bad = readKitti(dir + "/bad.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("bad.txt:2"), std::string::npos) << bad.message();
  fs::remove_all(dir);
}

TEST(Times, MalformedLine) {
  const std::string dir = tempDir();
  ASSERT_TRUE(writeFileAtomic(dir + "/times.txt", "0\n0.1 0.2\n").ok());
  Result<std::vector<double>> r = readTimes(dir + "/times.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("times.txt:2"), std::string::npos) << r.message();
  fs::remove_all(dir);
}

TEST(Trajectory, RelativeToFirst) {
  Trajectory t = sample();
  Trajectory r = relativeToFirst(t);
  EXPECT_LT((r[0].T.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  const SE3 expect = t[0].T.inverse() * t[3].T;
  EXPECT_LT((r[3].T.matrix() - expect.matrix()).norm(), 1e-9);
}

}  // namespace
}  // namespace dymslam
