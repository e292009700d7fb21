#include "dymslam/eval/feature_label_metrics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/temp_dir.h"

namespace dymslam {
namespace {

FeatureLabelRow row(double u, double v, int label, double disparity = 5) {
  FeatureLabelRow r;
  r.u = u;
  r.v = v;
  r.label = label;
  r.disparity = disparity;
  return r;
}

// A 10x10 mask: GT object 1 in the left half (x < 5), a boundary column (255) at x = 5,
// static background on the right.
cv::Mat mask() {
  cv::Mat m(10, 10, CV_32S, cv::Scalar(0));
  m.colRange(0, 5).setTo(1);
  m.col(5).setTo(255);
  return m;
}

TEST(FeatureLabels, PrecisionRecallAndStaticShareByHand) {
  FeatureLabelCounts c;
  c.add(mask(), {row(1, 1, 3), row(2, 2, 3), row(3.4, 3, -1),  // on the object: 2 of 3 labelled 3
                 row(7, 1, 3),                                  // background called object 3
                 row(8, 2, 0), row(9, 3, 0), row(8, 8, 0),      // background called static
                 row(5, 5, 3),                                  // boundary pixel: left out
                 row(1, 8, 3, -1),                              // no stereo match: left out
                 row(20, 2, 3)});                               // outside the image: left out
  ASSERT_TRUE(c.precision(1, 3));
  EXPECT_DOUBLE_EQ(*c.precision(1, 3), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*c.recall(1, 3), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*c.staticAsObject(), 1.0 / 4.0);
  EXPECT_FALSE(c.precision(1, 7));  // nothing labelled 7
  EXPECT_FALSE(c.recall(2, 3));     // no GT object 2
  // u = 4.6 rounds to 5, the boundary column
  FeatureLabelCounts d;
  d.add(mask(), {row(4.6, 1, 3)});
  EXPECT_FALSE(d.precision(1, 3));
}

TEST(FeatureLabels, FileIsReadByFrameAndABadLineIsNamed) {
  const std::string dir = test::uniqueTempDir("dymslam_feature_labels_test");
  const std::string path = dir + "/feature_labels.txt";
  std::ofstream(path) << "# frame track_id u v disparity label\n0 4 1.5 2.5 3.0 1\n0 5 1 2 -1 -1\n2 4 1.5 2.5 3.0 0\n";
  auto rows = readFeatureLabels(path);
  ASSERT_TRUE(rows.ok()) << rows.message();
  ASSERT_EQ(rows->size(), 2u);
  ASSERT_EQ(rows->at(0).size(), 2u);
  EXPECT_EQ(rows->at(0)[0].track_id, 4);
  EXPECT_DOUBLE_EQ(rows->at(0)[0].v, 2.5);
  EXPECT_EQ(rows->at(2)[0].label, 0);
  std::ofstream(path) << "0 4 1.5 2.5 3.0 1\n1 4 oops\n";
  auto bad = readFeatureLabels(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("line 2"), std::string::npos) << bad.message();
  EXPECT_FALSE(readFeatureLabels(dir + "/missing.txt").ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dymslam
