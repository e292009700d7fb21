#include "dymslam/core/logging.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace dymslam {

namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
std::mutex g_mutex;
const char* prefix(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug: return "[debug] ";
    case LogLevel::kInfo: return "";
    case LogLevel::kWarn: return "warning: ";
    case LogLevel::kError: return "error: ";
    default: return "";
  }
}
}  // namespace

void setLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel logLevel() { return static_cast<LogLevel>(g_level.load()); }

void logLine(LogLevel level, const std::string& line) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s%s\n", prefix(level), line.c_str());
  std::fflush(stderr);
}

}  // namespace dymslam
