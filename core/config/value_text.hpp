#pragma once
#include <optional>
#include <string>

#include "core/config/field_table.hpp"

// Internal to core/config: how values and ranges are spelled in YAML output and error messages.

namespace artslam::config_detail {

// Shortest text that reads back to the same double, always with a '.' so YAML 1.1 parsers
// (PyYAML) also see a float: 5 -> "5.0", 1e-08 -> "1.0e-08".
std::string yaml_double(double value);

// The field's current value as a YAML scalar.
std::string value_text(const ConfigItem& item);

// Human reading of a range: ">= 0", "> 0", "in [1, 64]", "in (0, 0.0001]".
std::string limits_text(const Limits& limits);

// Empty when the field holds a valid value, else the reason ("out of range: got -1, must be >= 0").
std::optional<std::string> range_problem(const ConfigItem& item);

}  // namespace artslam::config_detail
