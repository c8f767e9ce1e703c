#include "progress.h"

#include <unistd.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace coactive::cli {

Progress::Progress(bool enabled, std::string label)
    : enabled_(enabled), terminal_(isatty(STDERR_FILENO) != 0), label_(std::move(label)) {}

Progress::~Progress() { finish(); }

void Progress::finish() {
  if (drawn_) std::cerr << "\r\033[K" << std::flush;
  drawn_ = false;
}

void Progress::operator()(std::size_t done, std::size_t total) {
  if (!enabled_ || total == 0) return;
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / total);
    std::cerr << "\r" << label_ << " [" << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << done << "/" << total << std::flush;
    drawn_ = true;
    return;
  }
  const auto now = Clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < 2.0 || done == 0 || done >= total) return;
  if (lined_ && std::chrono::duration<double>(now - last_line_).count() < 10.0) return;
  const double left = elapsed * static_cast<double>(total - done) / static_cast<double>(done);
  std::ostringstream line;
  line << label_ << ": " << done << "/" << total << " (" << (100 * done / total) << "%), " << std::fixed
       << std::setprecision(0) << elapsed << " s elapsed, about " << std::ceil(left) << " s left\n";
  std::cerr << line.str() << std::flush;
  last_line_ = now;
  lined_ = true;
}

}  // namespace coactive::cli
