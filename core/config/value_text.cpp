#include "core/config/value_text.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace artslam::config_detail {
namespace {

std::string to_text(double value, std::chars_format format) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, format);
  return std::string(buffer.data(), result.ptr);
}

// Shortest text that reads back to the same double.
std::string shortest(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

// Also round-trip, but %g-like, which reads better in messages: 0.0001 rather than 1e-04.
std::string bound(double value) { return to_text(value, std::chars_format::general); }

}  // namespace

std::string yaml_double(double value) {
  std::string text = shortest(value);
  if (!std::isfinite(value)) return text;
  if (text.find('.') != std::string::npos) return text;
  const auto exponent = text.find('e');
  if (exponent == std::string::npos) return text + ".0";
  return text.insert(exponent, ".0");
}

std::string value_text(const ConfigItem& item) {
  struct Visitor {
    std::string operator()(bool* value) const { return *value ? "true" : "false"; }
    std::string operator()(int* value) const { return std::to_string(*value); }
    std::string operator()(double* value) const { return yaml_double(*value); }
    std::string operator()(const EnumSlot& slot) const {
      const auto index = slot.get();
      return index < slot.names.size() ? std::string(slot.names[index]) : "<invalid>";
    }
  };
  return std::visit(Visitor{}, item.ref);
}

std::string limits_text(const Limits& limits) {
  const bool has_min = std::isfinite(limits.min);
  const bool has_max = std::isfinite(limits.max);
  if (has_min && has_max)
    return "in " + std::string(limits.min_open ? "(" : "[") + bound(limits.min) + ", " + bound(limits.max) +
           (limits.max_open ? ")" : "]");
  if (has_min) return (limits.min_open ? "> " : ">= ") + bound(limits.min);
  if (has_max) return (limits.max_open ? "< " : "<= ") + bound(limits.max);
  return "finite";
}

std::optional<std::string> range_problem(const ConfigItem& item) {
  double value = 0.0;
  if (const auto* p = std::get_if<int*>(&item.ref)) {
    value = **p;
  } else if (const auto* q = std::get_if<double*>(&item.ref)) {
    value = **q;
    if (!std::isfinite(value)) return "must be a finite number, got " + shortest(value);
  } else if (const auto* slot = std::get_if<EnumSlot>(&item.ref)) {
    if (slot->get() >= slot->names.size()) return "invalid enum value";
    return std::nullopt;
  } else {
    return std::nullopt;  // bool: every value is valid
  }
  if (item.limits.contains(value)) return std::nullopt;
  return "out of range: got " + value_text(item) + ", must be " + limits_text(item.limits);
}

}  // namespace artslam::config_detail
