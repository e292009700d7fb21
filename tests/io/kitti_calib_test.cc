#include "dymslam/io/kitti_calib.h"

#include <gtest/gtest.h>

#include "io_test_util.h"

namespace dymslam {
namespace {

using test::contains;

// Shaped like the real KITTI odometry sequence 00 calib.txt (P2/P3 offset from P0).
const char* kCalib =
    "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n"
    "P1: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.861448000000e+02 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 0.000000000000e+00\n"
    "P2: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 4.538225000000e+01 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 -1.130887000000e-01 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 3.779761000000e-03\n"
    "P3: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.372877000000e+02 0.000000000000e+00 "
    "7.188560000000e+02 1.852157000000e+02 2.369057000000e+00 0.000000000000e+00 0.000000000000e+00 "
    "1.000000000000e+00 4.915215000000e-03\n"
    "Tr: 4.276802385584e-04 -9.999672484946e-01 -8.084491683471e-03 -1.198459927713e-02 "
    "-7.210626507497e-03 8.081198471645e-03 -9.999413164504e-01 -5.403984729748e-02 "
    "9.999738645903e-01 4.859485810390e-04 -7.206933692422e-03 -2.921968648686e-01\n";

TEST(KittiCalib, GrayUsesP0P1) {
  auto c = parseKittiCalib(kCalib, "calib.txt", true);
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_TRUE(c->rectified);
  EXPECT_DOUBLE_EQ(c->left.fx, 718.856);
  EXPECT_DOUBLE_EQ(c->left.fy, 718.856);
  EXPECT_DOUBLE_EQ(c->left.cx, 607.1928);
  EXPECT_DOUBLE_EQ(c->left.cy, 185.2157);
  EXPECT_NEAR(c->T_left_right.translation().x(), 386.1448 / 718.856, 1e-12);
  EXPECT_NEAR(c->T_left_right.translation().y(), 0, 1e-15);
  EXPECT_EQ(c->left.width, 0);  // calib.txt has no size
  EXPECT_DOUBLE_EQ(c->right.fx, c->left.fx);
}

TEST(KittiCalib, ColourUsesP2P3RelativeBaseline) {
  auto c = parseKittiCalib(kCalib, "calib.txt", false);
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_NEAR(c->baseline(), (45.38225 + 337.2877) / 718.856, 1e-12);  // ~0.532 m
  EXPECT_NEAR(c->baseline(), 0.5323, 1e-3);
}

TEST(KittiCalib, MalformedLineNamesFileAndLine) {
  std::string bad = kCalib;
  // Drop the last number of the P1 line.
  const size_t p1 = bad.find("P1:");
  const size_t eol = bad.find('\n', p1);
  const size_t last_space = bad.rfind(' ', eol);
  bad.erase(last_space, eol - last_space);
  auto c = parseKittiCalib(bad, "/x/calib.txt", true);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(contains(c.message(), "/x/calib.txt")) << c.message();
  EXPECT_TRUE(contains(c.message(), "line 2")) << c.message();
  EXPECT_TRUE(contains(c.message(), "expected 12 numbers")) << c.message();

  std::string nan_text = kCalib;
  nan_text.replace(nan_text.find("6.071928000000e+02"), 18, "abc");
  auto c2 = parseKittiCalib(nan_text, "calib.txt", true);
  ASSERT_FALSE(c2.ok());
  EXPECT_TRUE(contains(c2.message(), "'abc' is not a number")) << c2.message();

  // binary bytes in a number are quoted escaped, not written raw to the terminal
  std::string bin_text = kCalib;
  bin_text.replace(bin_text.find("6.071928000000e+02"), 18, std::string("\x89PNG\x1b[2J", 9));
  auto c3 = parseKittiCalib(bin_text, "calib.txt", true);
  ASSERT_FALSE(c3.ok());
  EXPECT_TRUE(contains(c3.message(), "\\x89PNG\\x1B[2J")) << c3.message();
  for (unsigned char ch : c3.message()) EXPECT_TRUE(ch == '\n' || (ch >= 32 && ch < 127)) << int(ch);
}

TEST(KittiCalib, MissingAndBrokenMatrices) {
  std::string only_gray = std::string(kCalib).substr(0, std::string(kCalib).find("P2:"));
  auto c = parseKittiCalib(only_gray, "calib.txt", false);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(contains(c.message(), "missing P2")) << c.message();

  // Baseline sign flipped: the right camera would be on the left.
  std::string flipped = kCalib;
  flipped.replace(flipped.find("-3.861448000000e+02"), 19, "3.861448000000e+02");
  auto f = parseKittiCalib(flipped, "calib.txt", true);
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(contains(f.message(), "baseline")) << f.message();

  // Zero focal length.
  std::string zero_f =
      "P0: 0 0 300 0 0 0 200 0 0 0 1 0\nP1: 0 0 300 -40 0 0 200 0 0 0 1 0\n";
  EXPECT_FALSE(parseKittiCalib(zero_f, "calib.txt", true).ok());

  auto missing = loadKittiCalib("/nonexistent/calib.txt", true);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(contains(missing.message(), "/nonexistent/calib.txt"));
}

}  // namespace
}  // namespace dymslam
