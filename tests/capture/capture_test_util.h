// Helpers for the capture tests: fake-camera environment, temp dirs, running
// the programs (posix_spawn; LD_PRELOAD with the fake shim is inherited).
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;
bool fakeCameraPreloaded();  // preload_guard.cc

namespace capture_test {

inline const char* kFakeDevice = "/dev/video42";

inline std::string corridorShort() { return std::string(DYMSLAM_SOURCE_DIR) + "/Examples/data/corridor_short"; }
inline std::string binDir() { return DYMSLAM_BIN_DIR; }

// Sets FAKE_V4L2_* for the scope (and clears the ones not given).
class FakeCameraEnv {
 public:
  using Vars = std::initializer_list<std::pair<std::string, std::string>>;
  FakeCameraEnv() : FakeCameraEnv(Vars{}) {}
  explicit FakeCameraEnv(Vars vars) {
    for (const char* k : {"FAKE_V4L2_SEQUENCE", "FAKE_V4L2_FORMATS", "FAKE_V4L2_LOOP", "FAKE_V4L2_MAX_FRAMES",
                          "FAKE_V4L2_UNPLUG_AFTER", "FAKE_V4L2_EIO_EVERY", "FAKE_V4L2_STALL_EVERY", "FAKE_V4L2_STALL_MS"})
      ::unsetenv(k);
    ::setenv("FAKE_V4L2_DEVICE", kFakeDevice, 1);
    for (const auto& [k, v] : vars) ::setenv(k.c_str(), v.c_str(), 1);
  }
  ~FakeCameraEnv() {
    for (const char* k : {"FAKE_V4L2_SEQUENCE", "FAKE_V4L2_FORMATS", "FAKE_V4L2_LOOP", "FAKE_V4L2_MAX_FRAMES",
                          "FAKE_V4L2_UNPLUG_AFTER", "FAKE_V4L2_EIO_EVERY", "FAKE_V4L2_STALL_EVERY", "FAKE_V4L2_STALL_MS"})
      ::unsetenv(k);
  }
};

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/dymslam_capture_XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline bool exists(const std::string& path) { return std::filesystem::exists(path); }

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

// Runs bin/<program> with args; stdout and stderr go to a file that is read back.
// sigint_after_s > 0: sends SIGINT (Ctrl-C) after that long.
inline RunResult runProgram(const std::string& program, const std::vector<std::string>& args,
                            double sigint_after_s = 0) {
  RunResult r;
  const std::string exe = binDir() + "/" + program;
  char log_tmpl[] = "/tmp/dymslam_capture_log_XXXXXX";
  const int log_fd = ::mkstemp(log_tmpl);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 1);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 2);
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ) == 0) {
    int status = 0;
    if (sigint_after_s > 0) {
      ::usleep(static_cast<useconds_t>(sigint_after_s * 1e6));
      ::kill(pid, SIGINT);
    }
    ::waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&fa);
  ::close(log_fd);
  r.output = readText(log_tmpl);
  ::unlink(log_tmpl);
  return r;
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace capture_test
