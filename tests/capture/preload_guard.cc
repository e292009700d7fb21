// Makes capture_test run with the fake V4L2 shim preloaded: if LD_PRELOAD does
// not name it yet, the process re-executes itself (same arguments) with
// LD_PRELOAD set, before gtest starts. The in-process V4l2Camera tests then
// go through the shim exactly like a program started with LD_PRELOAD.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

const bool kPreloaded = [] {
  const char* pre = std::getenv("LD_PRELOAD");
  if (pre && std::strstr(pre, "libfake_v4l2")) return true;
  if (std::getenv("CAPTURE_TEST_NO_REEXEC")) return false;  // loop guard
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (size_t pos = 0; pos < cmd.size();) {
    const size_t end = cmd.find('\0', pos);
    args.push_back(cmd.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::string preload = FAKE_V4L2_LIB;
  if (pre && *pre) preload += std::string(":") + pre;
  ::setenv("LD_PRELOAD", preload.c_str(), 1);
  ::setenv("CAPTURE_TEST_NO_REEXEC", "1", 1);
  ::execv("/proc/self/exe", argv.data());
  std::fprintf(stderr, "capture_test: cannot re-execute with LD_PRELOAD=%s\n", FAKE_V4L2_LIB);
  return false;
}();

}  // namespace

bool fakeCameraPreloaded() { return kPreloaded; }
