#pragma once

// Progress of a long command on stderr (docs/cli.md, "Progress").

#include <chrono>
#include <cstddef>
#include <string>

namespace coactive::cli {

/// On a terminal, a one-line bar redrawn in place; otherwise (a log file, a pipe, CI) a plain
/// line "LABEL: DONE/TOTAL (P%), S s elapsed, about R s left" once the command has run 2 s,
/// then at most every 10 s. Nothing is written when disabled.
class Progress {
 public:
  explicit Progress(bool enabled, std::string label = "sampling");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  /// Clears the bar before the command prints its result.
  void finish();
  void operator()(std::size_t done, std::size_t total);

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  bool terminal_;
  std::string label_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_line_{};
  bool drawn_ = false;
  bool lined_ = false;
};

}  // namespace coactive::cli
