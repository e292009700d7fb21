#include "dymslam/core/param_reader.h"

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

}  // namespace dymslam
