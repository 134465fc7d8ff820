#pragma once
#include <chrono>
#include <cstddef>
#include <string>

namespace artslam::cli {

// A one-line progress bar on stderr when it is a terminal; silent otherwise (logs stay clean).
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  void update(std::size_t done);
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace artslam::cli
