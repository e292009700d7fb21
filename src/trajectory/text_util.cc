#include "dymslam/trajectory/text_lines.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "dymslam/core/text_excerpt.h"

namespace dymslam::detail {

Status forEachDataLine(const std::string& text, const std::function<Status(int, const std::string&)>& fn) {
  size_t pos = 0;
  int line_no = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] != '#') {
      Status s = fn(line_no, line);
      if (!s) return s;
    }
    if (end == text.size()) break;
    pos = end + 1;
  }
  return Status::Ok();
}

bool parseNumbers(const std::string& line, std::vector<double>* out, const char* seps, bool allow_nan) {
  out->clear();
  std::string delims = std::string(" \t\r") + seps;
  size_t pos = 0;
  while (true) {
    pos = line.find_first_not_of(delims, pos);
    if (pos == std::string::npos) break;
    size_t end = line.find_first_of(delims, pos);
    if (end == std::string::npos) end = line.size();
    const std::string tok = line.substr(pos, end - pos);
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(tok.c_str(), &stop);
    if (stop == tok.c_str() || *stop != '\0' || std::isinf(v) || (std::isnan(v) && !allow_nan)) return false;
    out->push_back(v);
    pos = end;
  }
  return true;
}

std::string where(const std::string& name, int line) { return name + ":" + std::to_string(line); }

std::string excerpt(const std::string& line) { return textExcerpt(line); }

}  // namespace dymslam::detail
