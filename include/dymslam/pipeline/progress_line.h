// ProgressLine: per-frame progress on stderr, cheap enough to call every frame.
//
//   ProgressLine progress("tracking", frames.size());
//   for (i...) { ...; progress.update(i + 1, "kf 12 | obj 3"); }
//   progress.finish();
//
// On a TTY it redraws one line in place ("\r", at most every tty_refresh_s);
// otherwise (logs, CI) it prints a full line every every_frames frames or every
// every_seconds seconds, whichever comes first. A line reads
//   [tracking] frame 120/150 (80%) | 31.2 fps | ETA 0:01 | kf 12 | obj 3
// fps is measured since the previous printed line; ETA uses the mean rate since
// the first update. update() costs a clock read when nothing is printed; use
// due() to build an expensive `extra` text only when it will be shown.
// Not thread-safe: call it from one thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>
#include <string_view>

namespace dymslam {

struct ProgressOptions {
  enum class Mode { kAuto, kTty, kLines, kSilent };
  Mode mode = Mode::kAuto;      // kAuto: kTty if stderr is a terminal, else kLines
  std::size_t every_frames = 100;
  double every_seconds = 5.0;
  double tty_refresh_s = 0.1;
};

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;

  // total = 0: unknown (no percentage/ETA). out = nullptr: std::cerr (kAuto
  // picks kTty only then, and only if stderr is a terminal).
  explicit ProgressLine(std::string label, std::size_t total = 0, ProgressOptions options = {},
                        std::ostream* out = nullptr);
  ~ProgressLine();  // finish() if not done yet
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // `done` frames are complete. Prints when due.
  void update(std::size_t done, std::string_view extra = {});
  // Whether update(done) would print now.
  bool due(std::size_t done) const;
  // Prints the final state (ending the TTY line with a newline). Idempotent.
  void finish(std::string_view extra = {});

  // The text of a line for `done` frames at time `now` (for tests and logs).
  std::string format(std::size_t done, std::string_view extra, Clock::time_point now) const;
  ProgressOptions::Mode mode() const { return mode_; }
  std::size_t linesPrinted() const { return lines_; }

 private:
  void print(std::size_t done, std::string_view extra, Clock::time_point now);

  std::string label_;
  std::size_t total_;
  ProgressOptions options_;
  ProgressOptions::Mode mode_;
  std::ostream* out_;
  bool started_ = false, finished_ = false;
  Clock::time_point start_time_{}, last_print_time_{};
  std::size_t start_done_ = 0, last_print_done_ = 0, last_done_ = 0;
  std::string last_extra_;
  std::size_t lines_ = 0;
  std::size_t last_width_ = 0;
};

}  // namespace dymslam
