// Tests on ../shared/data skip where it is absent (a fresh clone has none), except where the
// environment sets DYMSLAM_REQUIRE_DATA=1 (CI, which has the data): there a test that would
// skip fails instead, so a data test cannot pass by not running.
//   DYMSLAM_SKIP_WITHOUT_DATA(!fs::exists(dir), "no " << dir);
#pragma once

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace dymslam::test {

inline bool dataRequired() {
  const char* v = std::getenv("DYMSLAM_REQUIRE_DATA");
  return v && std::strcmp(v, "0") != 0 && *v != '\0';
}

}  // namespace dymslam::test

// `missing`: true when the data is not there; the rest: what is missing (a stream expression).
#define DYMSLAM_SKIP_WITHOUT_DATA(missing, ...)                                                    \
  do {                                                                                             \
    if (missing) {                                                                                 \
      if (::dymslam::test::dataRequired()) FAIL() << "DYMSLAM_REQUIRE_DATA is set: " << __VA_ARGS__; \
      GTEST_SKIP() << __VA_ARGS__;                                                                 \
    }                                                                                              \
  } while (0)
