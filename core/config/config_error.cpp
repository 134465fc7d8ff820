#include "core/config/config_error.hpp"

#include <utility>

namespace artslam {
namespace {

std::string compose(const std::string& source, const std::string& key, const std::string& reason, int line,
                    int column) {
  std::string text = source;
  if (line > 0) text += ":" + std::to_string(line) + (column > 0 ? ":" + std::to_string(column) : "");
  text += ": ";
  if (!key.empty()) text += key + ": ";
  return text + reason;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::string key, std::string reason, int line, int column)
    : std::runtime_error(compose(source, key, reason, line, column)),
      source_(std::move(source)),
      key_(std::move(key)),
      reason_(std::move(reason)),
      line_(line),
      column_(column) {}

}  // namespace artslam
