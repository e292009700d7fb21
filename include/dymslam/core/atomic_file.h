// Files that are replaced atomically (write to a temporary beside the target,
// flush, rename), so a crash or Ctrl-C never leaves a half-written output.
#pragma once

#include <string>

#include "dymslam/core/result.h"

namespace dymslam {

// Writes `contents` to `path` atomically. Creates missing parent directories.
Status writeFileAtomic(const std::string& path, const std::string& contents);

// Creates a directory and its parents; ok if it exists.
Status makeDirs(const std::string& path);

// Reads a whole text file.
Result<std::string> readFile(const std::string& path);

// Why `path` cannot be read as a file, for a message: "does not exist", "is a directory, not a
// file" or "is not a regular file"; empty when it is a regular file.
std::string notAFileReason(const std::string& path);

}  // namespace dymslam
