// Small text helpers shared by the io parsers (private to dymslam_io).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace dymslam::io_detail {

std::string trim(const std::string& s);
std::vector<std::string> splitWhitespace(const std::string& s);
std::vector<std::string> split(const std::string& s, char sep);
bool startsWith(const std::string& s, const std::string& prefix);
std::string toLower(std::string s);

// Strict number parsing: the whole token must be a finite number.
std::optional<double> parseDouble(const std::string& token);
std::optional<long long> parseInt(const std::string& token);

bool isDirectory(const std::string& path);
bool isRegularFile(const std::string& path);
std::string joinPath(const std::string& a, const std::string& b);

// Sorted file names (not paths) in `dir` whose extension (lower-cased, with the
// dot) is one of `exts`.
std::vector<std::string> listFiles(const std::string& dir, const std::vector<std::string>& exts);

// Splits text into lines (handles \r\n).
std::vector<std::string> splitLines(const std::string& text);

}  // namespace dymslam::io_detail
