// Command-line parsing shared by the programs: CLI11's parse with the documented exit codes
// (0 after --help, 2 for any bad argument, CLI11's message printed) instead of CLI11's own
// (104-114), and a validator whose message reads well.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace dymslam::cli {

// -1: parsed, go on; else the exit code for main to return (0: help printed; 2: a bad
// argument, its message printed).
inline int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    app.exit(e);
    return 0;
  } catch (const CLI::CallForAllHelp& e) {
    app.exit(e);
    return 0;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  return -1;
}

// A finite number > 0 (CLI::PositiveNumber's message quotes the range up to DBL_MAX in full).
inline CLI::Validator positiveNumber() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const std::string bad = "must be a number > 0, got '" + s + "'";
        try {
          std::size_t pos = 0;
          const double v = std::stod(s, &pos);
          if (pos != s.size() || !std::isfinite(v) || !(v > 0)) return bad;
        } catch (const std::exception&) {
          return bad;
        }
        return std::string();
      },
      "> 0", "positive number");
}

}  // namespace dymslam::cli
