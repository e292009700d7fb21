// Minimal leveled logging to stderr (thread-safe, one line per call).
#pragma once

#include <sstream>
#include <string>

namespace dymslam {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3, kQuiet = 4 };

void setLogLevel(LogLevel level);
LogLevel logLevel();
void logLine(LogLevel level, const std::string& line);

namespace detail {
class LogStream {
 public:
  explicit LogStream(LogLevel level) : level_(level) {}
  ~LogStream() { logLine(level_, ss_.str()); }
  template <class T>
  LogStream& operator<<(const T& v) {
    ss_ << v;
    return *this;
  }

 private:
  LogLevel level_;
  std::ostringstream ss_;
};
}  // namespace detail

}  // namespace dymslam

#define DYM_LOG(level)                                                        \
  if (static_cast<int>(::dymslam::LogLevel::level) < static_cast<int>(::dymslam::logLevel())) \
    ;                                                                         \
  else                                                                        \
    ::dymslam::detail::LogStream(::dymslam::LogLevel::level)
#define LOG_DEBUG DYM_LOG(kDebug)
#define LOG_INFO DYM_LOG(kInfo)
#define LOG_WARN DYM_LOG(kWarn)
#define LOG_ERROR DYM_LOG(kError)
