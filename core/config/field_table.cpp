#include "core/config/field_table.hpp"

#include <type_traits>

#include "core/config/config.hpp"

namespace artslam::config_detail {
namespace {

// Visits a SlamConfig and records every section and field with its full key.
class Flattener {
 public:
  explicit Flattener(std::vector<ConfigItem>& items) : items_(items) {}

  void operator()(std::string_view name, bool& value, std::string_view description) {
    add(name, description, &value, {});
  }

  template <class T>
    requires std::is_same_v<T, int> || std::is_same_v<T, double>
  void operator()(std::string_view name, T& value, std::string_view description, Limits limits) {
    add(name, description, &value, limits);
  }

  template <NamedEnum E>
  void operator()(std::string_view name, E& value, std::string_view description) {
    EnumSlot slot{names_of<E>(), [&value] { return static_cast<std::size_t>(value); },
                  [&value](std::size_t index) { value = static_cast<E>(index); }};
    add(name, description, std::move(slot), {});
  }

  template <class S>
  void section(std::string_view name, S& sub, std::string_view description) {
    ConfigItem item;
    item.is_section = true;
    item.key = full_key(name);
    item.name = std::string(name);
    item.depth = depth_;
    item.description = description;
    items_.push_back(item);
    const std::string saved = prefix_;
    prefix_ = item.key;
    ++depth_;
    sub.visit(*this);
    --depth_;
    prefix_ = saved;
  }

 private:
  std::string full_key(std::string_view name) const {
    return prefix_.empty() ? std::string(name) : prefix_ + "." + std::string(name);
  }

  void add(std::string_view name, std::string_view description, FieldRef ref, Limits limits) {
    ConfigItem item;
    item.key = full_key(name);
    item.name = std::string(name);
    item.depth = depth_;
    item.description = description;
    item.ref = std::move(ref);
    item.limits = limits;
    items_.push_back(std::move(item));
  }

  std::vector<ConfigItem>& items_;
  std::string prefix_;
  int depth_ = 0;
};

}  // namespace

std::vector<ConfigItem> config_items(SlamConfig& config) {
  std::vector<ConfigItem> items;
  Flattener flattener(items);
  config.visit(flattener);
  return items;
}

const ConfigItem* find_item(const std::vector<ConfigItem>& items, std::string_view key) {
  for (const auto& item : items)
    if (item.key == key) return &item;
  return nullptr;
}

std::string parent_key(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? std::string() : std::string(key.substr(0, dot));
}

}  // namespace artslam::config_detail

namespace artslam {

std::vector<std::string> config_keys() {
  SlamConfig config;
  std::vector<std::string> keys;
  for (const auto& item : config_detail::config_items(config))
    if (!item.is_section) keys.push_back(item.key);
  return keys;
}

}  // namespace artslam
