#pragma once
#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/config/limits.hpp"
#include "core/config/slam_config.hpp"

// Internal to core/config: the field lists of slam_config.hpp flattened into one ordered table of
// type-erased entries, pointing into one SlamConfig. The loader, writers and validator walk it.

namespace artslam::config_detail {

struct EnumSlot {
  std::span<const std::string_view> names;
  std::function<std::size_t()> get;
  std::function<void(std::size_t)> set;
};

using FieldRef = std::variant<bool*, int*, double*, EnumSlot>;

struct ConfigItem {
  bool is_section = false;
  std::string key;   // full dotted key: "loop.scan_context.rings"
  std::string name;  // last component: "rings"
  int depth = 0;     // 0 = top-level section or field
  std::string_view description;
  FieldRef ref{};   // fields only
  Limits limits{};  // int and double fields only
};

// In visit() order; a section precedes its fields.
std::vector<ConfigItem> config_items(SlamConfig& config);

const ConfigItem* find_item(const std::vector<ConfigItem>& items, std::string_view key);

// "prefilter" for "prefilter.min_range"; "" for a top-level key.
std::string parent_key(std::string_view key);

}  // namespace artslam::config_detail
