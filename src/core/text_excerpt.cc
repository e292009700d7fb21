#include "dymslam/core/text_excerpt.h"

#include <cstdio>

namespace dymslam {

std::string textExcerpt(const std::string& text) {
  std::string out;
  std::size_t shown = 0;
  for (char ch : text) {
    if (shown >= 80) return out + "...";
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 32 && c < 127) {
      out += ch;
    } else if (c == '\t') {
      out += ' ';
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02X", c);
      out += buf;
    }
    ++shown;
  }
  return out;
}

}  // namespace dymslam
