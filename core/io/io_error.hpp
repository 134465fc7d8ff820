#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>

namespace artslam {

// Bad or missing input data. The message always names the file (and the line where there is one).
class IoError : public std::runtime_error {
 public:
  IoError(const std::filesystem::path& file, const std::string& reason)
      : std::runtime_error(file.string() + ": " + reason) {}
  IoError(const std::filesystem::path& file, std::size_t line, const std::string& reason)
      : std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + reason) {}
};

}  // namespace artslam
