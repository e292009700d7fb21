// DYMSLAM_SKIP_WITHOUT_DATA: a skip where the data is optional, a failure where it is required.
#include <cstdlib>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"

namespace {

void missingData() { DYMSLAM_SKIP_WITHOUT_DATA(true, "no " << "dev_x"); }

TEST(SharedData, ARequiredDataTestFailsInsteadOfSkipping) {
  const char* before = std::getenv("DYMSLAM_REQUIRE_DATA");
  const std::string saved = before ? before : "";
  setenv("DYMSLAM_REQUIRE_DATA", "1", 1);
  EXPECT_FATAL_FAILURE(missingData(), "DYMSLAM_REQUIRE_DATA is set: no dev_x");
  setenv("DYMSLAM_REQUIRE_DATA", "0", 1);
  EXPECT_FALSE(dymslam::test::dataRequired());
  if (before) setenv("DYMSLAM_REQUIRE_DATA", saved.c_str(), 1);
  else unsetenv("DYMSLAM_REQUIRE_DATA");
}

}  // namespace
