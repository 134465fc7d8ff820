#pragma once
#include <map>
#include <string>

#include "core/config/slam_config.hpp"

// Internal to core/config: which layer (file) last set each key, so an error found after all
// layers are applied (a cross-field rule) can still name the file and line responsible.

namespace artslam::config_detail {

struct Origin {
  int layer = -1;  // 0-based position in the layer list; -1 = the base config
  std::string source;
  int line = 0;
  int column = 0;
};

using Origins = std::map<std::string, Origin>;  // full key -> where it was last set

// validate() with provenance: keys absent from `origins` are reported as coming from
// `base_label`; an error nobody set is attributed to `fallback_source`.
void validate_layers(const SlamConfig& config, const Origins& origins, const std::string& fallback_source,
                     const std::string& base_label);

}  // namespace artslam::config_detail
