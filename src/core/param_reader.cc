#include "dymslam/core/param_reader.h"

#include "dymslam/core/atomic_file.h"

namespace dymslam {
namespace {
thread_local ParamKeyLog* key_log = nullptr;
}  // namespace

ParamKeyLog::ParamKeyLog() : outer_(key_log) { key_log = this; }
ParamKeyLog::~ParamKeyLog() { key_log = outer_; }

std::vector<std::string> unknownKeys(const cv::FileNode& root, const std::vector<std::string>& prefixes,
                                     const std::set<std::string>& known) {
  std::vector<std::string> out;
  if (root.empty() || !root.isMap()) return out;
  for (const std::string& key : root.keys())
    for (const std::string& p : prefixes)
      if (key.compare(0, p.size(), p) == 0 && !known.count(key)) {
        out.push_back(key);
        break;
      }
  return out;
}

cv::FileNode ParamReader::node(const char* name) const {
  if (key_log) key_log->add(prefix_ + name);
  if (root_.empty() || !root_.isMap()) return cv::FileNode();
  return root_[prefix_ + name];
}

void ParamReader::readInt(const char* name, int* v) {
  const cv::FileNode n = node(name);
  if (n.empty()) return;
  if (!n.isInt()) return fail(name, "must be an integer");
  *v = static_cast<int>(n);
}

void ParamReader::readUint(const char* name, std::uint32_t* v) {
  const cv::FileNode n = node(name);
  if (n.empty()) return;
  if (!n.isInt() || static_cast<int>(n) < 0) return fail(name, "must be a non-negative integer");
  *v = static_cast<std::uint32_t>(static_cast<int>(n));
}

void ParamReader::readDouble(const char* name, double* v) {
  const cv::FileNode n = node(name);
  if (n.empty()) return;
  if (!n.isReal() && !n.isInt()) return fail(name, "must be a number");
  *v = static_cast<double>(n);
}

void ParamReader::readBool(const char* name, bool* v) {
  const cv::FileNode n = node(name);
  if (n.empty()) return;
  if (!n.isInt() || (static_cast<int>(n) != 0 && static_cast<int>(n) != 1)) return fail(name, "must be 0 or 1");
  *v = static_cast<int>(n) != 0;
}

void ParamReader::readString(const char* name, std::string* v) {
  const cv::FileNode n = node(name);
  if (n.empty()) return;
  if (!n.isString()) return fail(name, "must be a string");
  *v = static_cast<std::string>(n);
}

Status ParamReader::status() const {
  if (errors_.empty()) return Status::Ok();
  return Error{joinMessages("", errors_)};
}

std::string joinMessages(const std::string& head, const std::vector<std::string>& messages) {
  std::string out = head;
  for (std::size_t i = 0; i < messages.size(); ++i) out += (i ? "; " : "") + messages[i];
  return out;
}

namespace {

struct KeyLine {
  std::string key, value;  // value: its first word (up to a blank or a comment)
  bool top = false;        // not indented: a key of the file's top-level map
};

// The "key: value" lines of a settings text (comments and lines without a colon left out).
std::vector<KeyLine> keyLines(const std::string& text) {
  std::vector<KeyLine> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t colon = line.find(':');
    const std::size_t k0 = line.find_first_not_of(" \t");
    if (colon == std::string::npos || k0 == std::string::npos || k0 >= colon || line[k0] == '#' || line[k0] == '%') continue;
    KeyLine kl;
    kl.top = k0 == 0;
    kl.key = line.substr(k0, line.find_last_not_of(" \t", colon - 1) + 1 - k0);
    const std::size_t v0 = line.find_first_not_of(" \t", colon + 1);
    if (v0 != std::string::npos) {
      const std::size_t v1 = line.find_first_of(" \t#\r", v0);
      kl.value = line.substr(v0, (v1 == std::string::npos ? line.size() : v1) - v0);
    }
    out.push_back(std::move(kl));
  }
  return out;
}

// |v| of an integer literal beyond 32 bits (false for anything else)
bool beyond32Bits(const std::string& value) {
  if (value.empty()) return false;
  const std::size_t d0 = value[0] == '-' || value[0] == '+' ? 1 : 0;
  if (d0 >= value.size() || value.find_first_not_of("0123456789", d0) != std::string::npos) return false;
  const std::size_t nz = value.find_first_not_of('0', d0);
  const std::string digits = nz == std::string::npos ? "0" : value.substr(nz);
  const std::string limit = value[0] == '-' ? "2147483648" : "2147483647";
  return digits.size() > limit.size() || (digits.size() == limit.size() && digits > limit);
}

}  // namespace

Status checkSettingsFile(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Error{text.message()};
  // (OpenCV's parser says "(buf)" for an empty file)
  if (text->empty()) return Error{"the file is empty"};
  const std::vector<std::string> bad = settingsTextProblems(*text);
  if (!bad.empty()) return Error{joinMessages("", bad)};
  return Status::Ok();
}

std::vector<std::string> settingsTextProblems(const std::string& text) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const KeyLine& kl : keyLines(text)) {
    if (beyond32Bits(kl.value)) out.push_back(kl.key + ": " + kl.value + " is out of range (32-bit integer)");
    if (kl.top && !seen.insert(kl.key).second) out.push_back(kl.key + " is given twice (only the first would count)");
  }
  return out;
}

}  // namespace dymslam
