#include <array>

#include "core/config/config.hpp"
#include "core/config/field_table.hpp"
#include "core/config/layer_origins.hpp"
#include "core/config/value_text.hpp"

namespace artslam {
namespace config_detail {
namespace {

// Constraints between two fields that no single range can express. Each guards a setting that
// would load fine but make a module silently useless.
struct CrossRule {
  const char* first;
  const char* second;
  bool (*holds)(const SlamConfig&);
  const char* statement;
};

const std::array<CrossRule, 5> kCrossRules{{
    {"prefilter.min_range", "prefilter.max_range",
     [](const SlamConfig& c) { return c.prefilter.min_range < c.prefilter.max_range; },
     "prefilter.min_range must be less than prefilter.max_range (else every point is cropped)"},
    {"pretracker.fine_resolution", "pretracker.coarse_resolution",
     [](const SlamConfig& c) { return c.pretracker.fine_resolution < c.pretracker.coarse_resolution; },
     "pretracker.fine_resolution must be less than pretracker.coarse_resolution (the second scale refines)"},
    {"pretracker.startup_resolution", "pretracker.coarse_resolution",
     [](const SlamConfig& c) {
       return c.pretracker.startup_resolution == 0.0 ||
              c.pretracker.startup_resolution > c.pretracker.coarse_resolution;
     },
     "pretracker.startup_resolution must be 0 (off) or more than pretracker.coarse_resolution (it widens "
     "the first step)"},
    {"prefilter.radius_search", "prefilter.downsample_resolution",
     [](const SlamConfig& c) {
       const auto& p = c.prefilter;
       return p.outlier_removal_method != OutlierRemovalMethod::kRadius ||
              p.downsample_method == DownsampleMethod::kNone || p.radius_search > p.downsample_resolution;
     },
     "prefilter.radius_search must exceed prefilter.downsample_resolution when radius outlier removal "
     "follows downsampling (else points have no neighbours and nearly all are removed)"},
    {"floor.ransac_distance", "floor.height_clip_range",
     [](const SlamConfig& c) { return c.floor.ransac_distance < c.floor.height_clip_range; },
     "floor.ransac_distance must be less than floor.height_clip_range (the inlier band must fit in the clip)"},
}};

Origin origin_of(const Origins& origins, const std::string& key, const std::string& base_label) {
  const auto it = origins.find(key);
  return it != origins.end() ? it->second : Origin{-1, base_label, 0, 0};
}

}  // namespace

void validate_layers(const SlamConfig& config, const Origins& origins, const std::string& fallback_source,
                     const std::string& base_label) {
  SlamConfig copy = config;  // the field table needs mutable references; validation only reads
  const auto items = config_items(copy);

  for (const auto& item : items) {
    if (item.is_section) continue;
    if (auto problem = range_problem(item)) {
      const Origin where = origin_of(origins, item.key, base_label);
      throw ConfigError(where.layer >= 0 ? where.source : fallback_source, item.key, *problem, where.line,
                        where.column);
    }
  }

  for (const auto& rule : kCrossRules) {
    if (rule.holds(config)) continue;
    const Origin a = origin_of(origins, rule.first, base_label);
    const Origin b = origin_of(origins, rule.second, base_label);
    // Blame the key set last: that is the edit which broke the rule.
    const bool blame_second = b.layer > a.layer;
    const Origin& blamed = blame_second ? b : a;
    const auto describe = [&](const char* key, const Origin& o) {
      return std::string(key) + " = " + value_text(*find_item(items, key)) + " from " + o.source;
    };
    throw ConfigError(blamed.layer >= 0 ? blamed.source : fallback_source, blame_second ? rule.second : rule.first,
                      std::string(rule.statement) + "; got " + describe(rule.first, a) + ", " +
                          describe(rule.second, b),
                      blamed.line, blamed.column);
  }
}

}  // namespace config_detail

void validate(const SlamConfig& config, const std::string& source_name) {
  config_detail::validate_layers(config, {}, source_name, source_name);
}

}  // namespace artslam
