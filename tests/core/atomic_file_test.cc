#include "dymslam/core/atomic_file.h"

#include "common/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace dymslam {

TEST(AtomicFileTest, WritesReplacesAndCreatesParents) {
  const std::filesystem::path dir = test::uniqueTempDir("dymslam_atomic_test");
  const std::string path = (dir / "a" / "b.txt").string();
  ASSERT_TRUE(writeFileAtomic(path, "first"));
  ASSERT_TRUE(writeFileAtomic(path, "second"));
  auto r = readFile(path);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "second");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove_all(dir);
}

TEST(AtomicFileTest, ReportsUnwritablePath) {
  const Status s = writeFileAtomic("/proc/definitely/not/here.txt", "x");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/proc/definitely"), std::string::npos);
  EXPECT_FALSE(readFile("/nonexistent/file").ok());
}

}  // namespace dymslam
