#pragma once
#include <stdexcept>
#include <string>

namespace artslam {

// A config file or value that cannot be used. what() reads
//   "<source>:<line>:<column>: <full.key>: <reason>"
// leaving out the parts that are unknown (no line for values set in code, no key for syntax errors).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string source, std::string key, std::string reason, int line = 0, int column = 0);

  const std::string& source() const { return source_; }  // file name, or the caller's label
  const std::string& key() const { return key_; }        // e.g. "registration.max_iterations"
  const std::string& reason() const { return reason_; }
  int line() const { return line_; }  // 1-based; 0 = unknown
  int column() const { return column_; }

 private:
  std::string source_, key_, reason_;
  int line_, column_;
};

}  // namespace artslam
