#include "dymslam/core/param_reader.h"
#include "dymslam/core/text_excerpt.h"

#include <gtest/gtest.h>

namespace dymslam {

TEST(ParamReaderTest, ReadsPresentKeysKeepsDefaultsAndReportsEveryBadKey) {
  cv::FileStorage fs(
      "%YAML:1.0\nM.a: 3\nM.b: 2.5\nM.c: 1\nM.s: hello\nM.bad_int: 1.5\nM.bad_bool: 2\nM.neg: -1\n",
      cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ParamReader r(fs.root(), "M.");
  int a = 0, missing = 7, bad_int = 0;
  double b = 0;
  bool c = false, bad_bool = false;
  std::string s;
  std::uint32_t neg = 5;
  r.readInt("a", &a);
  r.readInt("missing", &missing);
  r.readDouble("b", &b);
  r.readBool("c", &c);
  r.readString("s", &s);
  r.readInt("bad_int", &bad_int);
  r.readBool("bad_bool", &bad_bool);
  r.readUint("neg", &neg);
  EXPECT_EQ(a, 3);
  EXPECT_EQ(missing, 7);
  EXPECT_DOUBLE_EQ(b, 2.5);
  EXPECT_TRUE(c);
  EXPECT_EQ(s, "hello");
  EXPECT_EQ(neg, 5u);
  ASSERT_EQ(r.errors().size(), 3u);
  const Status st = r.status();
  ASSERT_FALSE(st.ok());
  for (const char* k : {"M.bad_int", "M.bad_bool", "M.neg"}) EXPECT_NE(st.message().find(k), std::string::npos) << k;
}

TEST(ParamReaderTest, EmptyRootReadsNothing) {
  ParamReader r(cv::FileNode(), "M.");
  int a = 4;
  r.readInt("a", &a);
  EXPECT_EQ(a, 4);
  EXPECT_TRUE(r.status().ok());
}

TEST(ParamReader, IntegerLiteralsBeyond32BitsAreFound) {
  // (OpenCV's FileStorage reads 4294969296 as 2000 and -2147483649 as 2147483647)
  const std::vector<std::string> bad = settingsTextProblems(
      "%YAML:1.0\nTracker.n_features: 4294969296\nSegmentation.min_object_features: -2147483649\n"
      "  Dense.x:   99999999999999999999   # comment\nA.ok: 2147483647\nA.neg: -2147483648\nA.zeros: 0000000000002\n"
      "A.real: 4294969296.5\nA.text: 4294969296abc\n# C.commented: 4294969296\nA.list: [1, 2]\n");
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_NE(bad[0].find("Tracker.n_features: 4294969296"), std::string::npos) << bad[0];
  EXPECT_NE(bad[1].find("Segmentation.min_object_features: -2147483649"), std::string::npos) << bad[1];
  EXPECT_NE(bad[2].find("Dense.x"), std::string::npos) << bad[2];
  EXPECT_TRUE(settingsTextProblems("").empty());
  EXPECT_TRUE(settingsTextProblems("a:\n:\n : 1\n").empty());
}

TEST(ParamReader, ATopLevelKeyGivenTwiceIsFound) {
  // (FileStorage keeps the first silently); nested keys of two matrices are not duplicates
  const std::vector<std::string> bad = settingsTextProblems(
      "%YAML:1.0\nTracker.n_features: 1000\nLEFT.K: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
      "RIGHT.K: !!opencv-matrix\n   rows: 3\n   cols: 3\nTracker.n_features: 3000\n");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].find("Tracker.n_features is given twice"), std::string::npos) << bad[0];
}

TEST(TextExcerpt, BytesThatAreNotPrintableAsciiAreEscapedAndLongTextCut) {
  EXPECT_EQ(textExcerpt("abc 1.5"), "abc 1.5");
  EXPECT_EQ(textExcerpt(std::string("a\x01\xff\tb", 5)), "a\\x01\\xFF b");
  const std::string e = textExcerpt(std::string(200, 'x'));
  EXPECT_EQ(e, std::string(80, 'x') + "...");
  for (unsigned char c : textExcerpt(std::string("\x80\x00\x1b[31m", 7))) EXPECT_TRUE(c >= 32 && c < 127) << int(c);
}

}  // namespace dymslam
