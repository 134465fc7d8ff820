#include <nlohmann/json.hpp>

#include <algorithm>

#include "core/config/config.hpp"
#include "core/config/field_table.hpp"

namespace artslam {

std::string to_json(const SlamConfig& config, int indent) {
  SlamConfig copy = config;  // the field table needs mutable references; writing only reads
  // ordered_json keeps the field-list order, so the record reads like the YAML.
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  for (const auto& item : config_detail::config_items(copy)) {
    std::string pointer = "/" + item.key;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    auto& slot = root[nlohmann::ordered_json::json_pointer(pointer)];
    if (item.is_section) {
      slot = nlohmann::ordered_json::object();
      continue;
    }
    struct Visitor {
      nlohmann::ordered_json operator()(bool* value) const { return *value; }
      nlohmann::ordered_json operator()(int* value) const { return *value; }
      nlohmann::ordered_json operator()(double* value) const { return *value; }
      nlohmann::ordered_json operator()(const config_detail::EnumSlot& e) const {
        const auto index = e.get();
        return index < e.names.size() ? std::string(e.names[index]) : std::string("<invalid>");
      }
    };
    slot = std::visit(Visitor{}, item.ref);
  }
  return root.dump(indent);
}

}  // namespace artslam
