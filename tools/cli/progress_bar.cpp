#include "tools/cli/progress_bar.hpp"

#include <unistd.h>

#include <cstdio>

namespace artslam::cli {

ProgressBar::ProgressBar(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::seconds(1)) {}

void ProgressBar::update(std::size_t done) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
  std::string bar(static_cast<std::size_t>(filled), '=');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r%s [%s] %zu/%zu  %.1f/s", label_.c_str(), bar.c_str(), done, total_, rate);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!tty_) return;
  update(total_);
  std::fprintf(stderr, "\n");
}

}  // namespace artslam::cli
