// Helpers for the line-oriented text formats (trajectories, ground truth, the run's velocity files).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dymslam/core/result.h"

namespace dymslam::detail {

// Calls fn(line_number, line) for each line that is not blank and does not
// start (after whitespace) with '#'. Stops at the first error fn returns.
Status forEachDataLine(const std::string& text, const std::function<Status(int, const std::string&)>& fn);

// Splits `line` on whitespace and the characters in `seps` and parses every
// token as a double; false if a token is not a finite number (or "nan", with allow_nan).
bool parseNumbers(const std::string& line, std::vector<double>* out, const char* seps = "", bool allow_nan = false);

std::string where(const std::string& name, int line);

// The line for an error message: control characters shown as '?', at most 80 characters.
std::string excerpt(const std::string& line);

}  // namespace dymslam::detail
