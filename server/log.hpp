#pragma once
#include <mutex>
#include <string>
#include <string_view>

namespace artslam::server {

enum class LogLevel { kDebug, kInfo, kWarn, kError };
LogLevel parse_log_level(std::string_view text);  // debug | info | warn | error; std::invalid_argument otherwise
std::string_view to_string(LogLevel level);

// Lines on stderr with a UTC time and a level; below `level` is dropped. Thread safe (one line at a time).
class Logger {
 public:
  explicit Logger(LogLevel level = LogLevel::kInfo) : level_(level) {}
  void log(LogLevel level, std::string_view message);
  void debug(std::string_view m) { log(LogLevel::kDebug, m); }
  void info(std::string_view m) { log(LogLevel::kInfo, m); }
  void warn(std::string_view m) { log(LogLevel::kWarn, m); }
  void error(std::string_view m) { log(LogLevel::kError, m); }
  bool enabled(LogLevel level) const { return level >= level_; }

 private:
  LogLevel level_;
  std::mutex mutex_;
};

}  // namespace artslam::server
