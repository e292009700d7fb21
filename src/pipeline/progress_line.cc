#include "dymslam/pipeline/progress_line.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>

namespace dymslam {
namespace {

double seconds(ProgressLine::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string formatDuration(double s) {
  if (!(s >= 0) || s > 360000) return "?";
  const long total = static_cast<long>(s + 0.5);
  char buf[32];
  if (total >= 3600)
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  else
    std::snprintf(buf, sizeof(buf), "%ld:%02ld", total / 60, total % 60);
  return buf;
}

}  // namespace

ProgressLine::ProgressLine(std::string label, std::size_t total, ProgressOptions options,
                           std::ostream* out)
    : label_(std::move(label)), total_(total), options_(options), mode_(options.mode),
      out_(out ? out : &std::cerr) {
  if (mode_ == ProgressOptions::Mode::kAuto)
    mode_ = isatty(STDERR_FILENO) && out == nullptr ? ProgressOptions::Mode::kTty
                                                    : ProgressOptions::Mode::kLines;
  if (options_.every_frames == 0) options_.every_frames = 1;
}

ProgressLine::~ProgressLine() {
  if (started_) finish(last_extra_);
}

bool ProgressLine::due(std::size_t done) const {
  if (mode_ == ProgressOptions::Mode::kSilent || finished_) return false;
  if (!started_) return true;
  const double since = seconds(Clock::now() - last_print_time_);
  if (mode_ == ProgressOptions::Mode::kTty) return since >= options_.tty_refresh_s;
  return done >= last_print_done_ + options_.every_frames || since >= options_.every_seconds;
}

void ProgressLine::update(std::size_t done, std::string_view extra) {
  if (mode_ == ProgressOptions::Mode::kSilent || finished_) return;
  const Clock::time_point now = Clock::now();
  if (!started_) {
    started_ = true;
    start_time_ = last_print_time_ = now;
    start_done_ = last_print_done_ = done;
  }
  last_done_ = done;
  const double since = seconds(now - last_print_time_);
  bool print_now;
  if (mode_ == ProgressOptions::Mode::kTty)
    print_now = lines_ == 0 || since >= options_.tty_refresh_s;
  else
    print_now = done >= last_print_done_ + options_.every_frames || since >= options_.every_seconds;
  if (print_now) {
    print(done, extra, now);
  } else if (!extra.empty()) {
    last_extra_.assign(extra);  // kept for finish() from the destructor
  }
}

void ProgressLine::finish(std::string_view extra) {
  if (finished_ || mode_ == ProgressOptions::Mode::kSilent) {
    finished_ = true;
    return;
  }
  if (started_) {
    const std::string text(extra.empty() ? std::string_view(last_extra_) : extra);
    print(last_done_, text, Clock::now());
  }
  if (mode_ == ProgressOptions::Mode::kTty && lines_ > 0) {
    *out_ << '\n';
    out_->flush();
  }
  finished_ = true;
}

std::string ProgressLine::format(std::size_t done, std::string_view extra, Clock::time_point now) const {
  std::ostringstream s;
  s << '[' << label_ << "] frame " << done;
  if (total_ > 0) s << '/' << total_ << " (" << (100 * done / total_) << "%)";
  char fps_buf[32];
  const double dt = seconds(now - last_print_time_);
  const double recent =
      dt > 0 ? (static_cast<double>(done) - static_cast<double>(last_print_done_)) / dt : 0.0;
  const double mean_dt = seconds(now - start_time_);
  const double mean =
      mean_dt > 0 ? (static_cast<double>(done) - static_cast<double>(start_done_)) / mean_dt : 0.0;
  std::snprintf(fps_buf, sizeof(fps_buf), "%.1f", done > last_print_done_ ? recent : mean);
  s << " | " << fps_buf << " fps";
  if (total_ > 0 && done < total_ && mean > 0)
    s << " | ETA " << formatDuration(static_cast<double>(total_ - done) / mean);
  else if (total_ > 0 && done >= total_)
    s << " | " << formatDuration(mean_dt) << " total";
  if (!extra.empty()) s << " | " << extra;
  return s.str();
}

void ProgressLine::print(std::size_t done, std::string_view extra, Clock::time_point now) {
  std::string line = format(done, extra, now);
  last_extra_.assign(extra);
  if (mode_ == ProgressOptions::Mode::kTty) {
    // Pad with spaces to wipe a longer previous line.
    const std::size_t width = line.size();
    if (width < last_width_) line.append(last_width_ - width, ' ');
    last_width_ = width;
    line.insert(line.begin(), '\r');
  } else {
    line.push_back('\n');
  }
  out_->write(line.data(), static_cast<std::streamsize>(line.size()));
  out_->flush();
  ++lines_;
  last_print_time_ = now;
  last_print_done_ = done;
}

}  // namespace dymslam
