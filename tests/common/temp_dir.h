// A unique temporary directory per test (mkdtemp), so that tests running in
// parallel processes (ctest -j) or two test runs at once never share files.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace dymslam::test {

inline std::string uniqueTempDir(const std::string& prefix) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const char* dir = ::mkdtemp(buf.data());
  return dir ? std::string(dir) : tmpl;
}

}  // namespace dymslam::test
