// Reads one module's parameters from a settings file (OpenCV FileStorage YAML,
// ORB-SLAM style flat keys such as "Tracker.n_features"). A missing key keeps
// the default already in the struct; a key of the wrong type is recorded, and
// status() reports every bad key at once.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core/persistence.hpp>

#include "dymslam/core/result.h"

namespace dymslam {

class ParamReader {
 public:
  // prefix: e.g. "Tracker." (keys are read as prefix + name).
  ParamReader(const cv::FileNode& root, std::string prefix) : root_(root), prefix_(std::move(prefix)) {}

  void readInt(const char* name, int* v);
  void readUint(const char* name, std::uint32_t* v);  // non-negative integer
  void readDouble(const char* name, double* v);       // integer or real
  void readBool(const char* name, bool* v);           // 0 or 1
  void readString(const char* name, std::string* v);

  // Records a failed range/consistency check of an already read value.
  void fail(const std::string& name, const std::string& what) { errors_.push_back(prefix_ + name + " " + what); }

  const std::vector<std::string>& errors() const { return errors_; }
  // Ok, or one error listing every bad key ("; "-separated).
  Status status() const;

 private:
  cv::FileNode node(const char* name) const;

  cv::FileNode root_;
  std::string prefix_;
  std::vector<std::string> errors_;
};

// While one lives, the keys that ParamReaders on this thread look up are recorded (to find the
// keys of a settings file that no module reads: a misspelt key would otherwise be ignored).
class ParamKeyLog {
 public:
  ParamKeyLog();
  ~ParamKeyLog();
  ParamKeyLog(const ParamKeyLog&) = delete;
  ParamKeyLog& operator=(const ParamKeyLog&) = delete;
  const std::set<std::string>& keys() const { return keys_; }
  void add(const std::string& key) { keys_.insert(key); }

 private:
  std::set<std::string> keys_;
  ParamKeyLog* outer_;
};

// The top-level keys of `root` that start with one of `prefixes` and are not in `known`.
std::vector<std::string> unknownKeys(const cv::FileNode& root, const std::vector<std::string>& prefixes,
                                     const std::set<std::string>& known);

// What OpenCV's FileStorage would let pass silently in a settings file's text, checked before it
// is parsed: an integer literal beyond 32 bits ("Key: 4294969296", read as 2000, past every
// range check) and a top-level key given twice (the first would win). One message each.
std::vector<std::string> settingsTextProblems(const std::string& text);
// A settings file read and checked before it is parsed: Ok, or why not ("is empty", the
// problems of settingsTextProblems, or why it cannot be read).
Status checkSettingsFile(const std::string& path);

// Joins messages with "; " after `head` (empty list: empty string).
std::string joinMessages(const std::string& head, const std::vector<std::string>& messages);

}  // namespace dymslam
