#include <algorithm>

#include "core/config/config.hpp"
#include "core/config/field_table.hpp"
#include "core/config/value_text.hpp"

namespace artslam {

std::string to_yaml(const SlamConfig& config) {
  SlamConfig copy = config;  // the field table needs mutable references; writing only reads
  const auto items = config_detail::config_items(copy);
  // Comments start in one column so the file reads as a table.
  constexpr std::size_t kCommentColumn = 44;
  std::string out = "# ART-SLAM configuration: every key, with its effective value.\n";
  for (const auto& item : items) {
    const std::string indent(static_cast<std::size_t>(item.depth) * 2, ' ');
    if (item.is_section && item.depth == 0) out += "\n";
    std::string line = indent + item.name + ":";
    std::string comment(item.description);
    if (!item.is_section) {
      line += " " + config_detail::value_text(item);
      if (const auto* slot = std::get_if<config_detail::EnumSlot>(&item.ref)) {
        comment += " [";
        for (std::size_t i = 0; i < slot->names.size(); ++i) comment += (i ? " | " : "") + std::string(slot->names[i]);
        comment += "]";
      }
    }
    line.resize(std::max(line.size() + 2, kCommentColumn), ' ');
    out += line + "# " + comment + "\n";
  }
  return out;
}

}  // namespace artslam
