#pragma once
// The two ways an analysis can fail, kept apart so that a command can tell the user whether the
// run's files are at fault (exit 2) or the plotting tool is (exit 3).
#include <stdexcept>
#include <string>

namespace fisherkit::analysis {

/// A run's file is missing, empty, malformed or holds a value that is not a number. The message
/// names the file and, where it applies, the line and the column.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// gnuplot could not be started or failed on a script. The message names the script and carries
/// gnuplot's own error text. Tables written before the figures are kept.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace fisherkit::analysis
