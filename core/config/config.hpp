#pragma once
#include <string>
#include <vector>

#include "core/config/config_error.hpp"
#include "core/config/slam_config.hpp"

// Loading, checking and printing SlamConfig. All of it is generic over the field lists in
// slam_config.hpp; nothing here names a field except the cross-field rules in validate.cpp.

namespace artslam {

// Overlays a YAML mapping holding any subset of the sections/keys onto `config`, then validates
// the result. Strong guarantee: on ConfigError, `config` is unchanged. `source_name` (usually the
// file path) is what error messages name. Returns the full keys the text set, in file order.
std::vector<std::string> apply_yaml(SlamConfig& config, const std::string& yaml_text,
                                    const std::string& source_name);
std::vector<std::string> apply_yaml_file(SlamConfig& config, const std::string& path);

// Defaults overlaid with one partial file.
SlamConfig load_config(const std::string& path);

// Defaults overlaid with each file in order (e.g. default.yaml, kitti.yaml, the user's -c file).
// Cross-field rules are checked once, on the final result, so a later layer may fix an earlier one.
SlamConfig load_config_layers(const std::vector<std::string>& paths);

// Every field within its range and the cross-field rules hold; throws ConfigError naming the key.
void validate(const SlamConfig& config, const std::string& source_name = "config");

// The complete effective config, every key present, with the field descriptions as comments.
// Loading it onto any SlamConfig reproduces `config` exactly.
std::string to_yaml(const SlamConfig& config);

// The same as a JSON object ({"prefilter": {"min_range": 1.0, ...}, ...}), for run records.
std::string to_json(const SlamConfig& config, int indent = 2);

// All full keys ("prefilter.min_range", "loop.scan_context.rings", ...) in field-list order.
std::vector<std::string> config_keys();

}  // namespace artslam
