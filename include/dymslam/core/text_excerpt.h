// Text from an input file quoted in a message: at most 80 bytes, and bytes that are not
// printable ASCII (control characters, binary, UTF-8 continuation bytes) as \xNN, so a binary
// file does not write raw bytes to the terminal.
#pragma once

#include <string>

namespace dymslam {

std::string textExcerpt(const std::string& text);

}  // namespace dymslam
