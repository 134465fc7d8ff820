#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <optional>
#include <sstream>

#include "core/config/config.hpp"
#include "core/config/field_table.hpp"
#include "core/config/layer_origins.hpp"
#include "core/config/value_text.hpp"

namespace artslam {
namespace config_detail {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// What the file holds where a value was expected, for "expected X, got Y" messages.
std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the quoted string \"" + node.Scalar() + "\"" : "'" + node.Scalar() + "'";
    default: return "an undefined node";
  }
}

bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

std::string lower(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

enum class Parsed { kOk, kNotANumber, kTooLarge };

template <class T>
Parsed parse_number(std::string_view text, T& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return Parsed::kNotANumber;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  if (result.ptr != text.data() + text.size()) return Parsed::kNotANumber;
  if (result.ec == std::errc::result_out_of_range) return Parsed::kTooLarge;
  return result.ec == std::errc{} ? Parsed::kOk : Parsed::kNotANumber;
}

// The dotted path of the last key written before `line` (0-based), found from indentation.
// A syntax error is usually reported just after the construct at fault, so this names the key
// the user should look at; the parser itself cannot say.
std::string key_before_line(const std::string& text, int line) {
  std::vector<std::pair<std::size_t, std::string>> path;  // (indent, name)
  std::istringstream in(text);
  std::string row;
  for (int i = 0; i < line && std::getline(in, row); ++i) {
    const auto indent = row.find_first_not_of(' ');
    if (indent == std::string::npos || row[indent] == '#') continue;
    auto end = indent;
    while (end < row.size() && (std::isalnum(static_cast<unsigned char>(row[end])) || row[end] == '_')) ++end;
    if (end == indent || end >= row.size() || row[end] != ':') continue;
    while (!path.empty() && path.back().first >= indent) path.pop_back();
    path.emplace_back(indent, row.substr(indent, end - indent));
  }
  std::string key;
  for (const auto& [indent, name] : path) key += (key.empty() ? "" : ".") + name;
  return key;
}

// Applies one YAML text to the fields of `items`, checking every value as it goes.
class LayerLoader {
 public:
  LayerLoader(const std::vector<ConfigItem>& items, const std::string& source) : items_(items), source_(source) {}

  struct SetKey {
    std::string key;
    int line = 0;
    int column = 0;
  };

  // The line (1-based) of a document marker ('---' or '...' at the start of a line) after the first
  // document's content, if any.
  static std::optional<int> second_document_line(const std::string& text) {
    std::istringstream in(text);
    bool content = false;
    int n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      const bool marker = (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0) &&
                          (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
      if (marker && content) return n;
      const auto first = line.find_first_not_of(" \t\r");
      if (!marker && first != std::string::npos && line[first] != '#' && line[0] != '%') content = true;
    }
    return std::nullopt;
  }

  // Anything but blank lines, comments, directives and document markers, or an explicit null.
  static bool has_content(const std::string& text) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#' || line[0] == '%') continue;
      const std::string rest = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
      if (rest == "---" || rest == "..." || rest == "~" || rest == "null" || rest == "{}") continue;
      return true;
    }
    return false;
  }

  std::vector<SetKey> load(const std::string& text) {
    // One document: YAML::Load, not LoadAll, which loops forever on a text that starts with ',' (yaml-cpp 0.7;
    // found by tests/fuzz/fuzz_config: a session's 10 KB overlay held a server thread for good). A second
    // document is found by its marker instead.
    std::vector<YAML::Node> documents;
    try {
      documents.push_back(YAML::Load(text));
      if (const auto line = second_document_line(text))
        throw ConfigError(source_, "", "expected one YAML document, found another at line " + std::to_string(*line), *line, 1);
    } catch (const YAML::ParserException& e) {
      const std::string near = key_before_line(text, e.mark.line);
      throw ConfigError(source_, "",
                        "YAML syntax error: " + e.msg + (near.empty() ? "" : " (after key '" + near + "')"),
                        e.mark.line + 1, e.mark.column + 1);
    } catch (const YAML::Exception& e) {
      throw ConfigError(source_, "", std::string("YAML error: ") + e.what());
    }
    if (documents.size() > 1)
      fail("", documents[1].Mark(), "expected one YAML document, found " + std::to_string(documents.size()));
    if (documents[0].IsNull() && has_content(text))  // what Load makes of a stray ',' and the like
      throw ConfigError(source_, "", "not a YAML mapping of sections (the text holds no key: value)", 1, 1);
    if (!documents.empty() && !documents[0].IsNull()) {
      if (!documents[0].IsMap())
        fail("", documents[0].Mark(), "expected a mapping of sections at the top level, got " +
                                          describe(documents[0]));
      load_mapping(documents[0], "");
    }
    return std::move(set_);
  }

 private:
  [[noreturn]] void fail(const std::string& key, const YAML::Mark& mark, const std::string& reason) const {
    const bool known = !mark.is_null() && mark.line >= 0;
    throw ConfigError(source_, key, reason, known ? mark.line + 1 : 0, known ? mark.column + 1 : 0);
  }

  void load_mapping(const YAML::Node& mapping, const std::string& prefix) {
    std::set<std::string> seen;
    for (const auto& entry : mapping) {
      const YAML::Node& key_node = entry.first;
      const YAML::Node& value = entry.second;
      if (!key_node.IsScalar())
        fail(prefix, key_node.Mark(), "keys must be plain names, got " + describe(key_node));
      const std::string key = prefix.empty() ? key_node.Scalar() : prefix + "." + key_node.Scalar();
      if (!seen.insert(key_node.Scalar()).second) fail(key, key_node.Mark(), "duplicate key");
      const ConfigItem* item = find_item(items_, key);
      if (item == nullptr) fail(key, key_node.Mark(), "unknown key" + suggestion(key, key_node.Scalar()));
      if (item->is_section) {
        if (value.IsNull()) continue;  // a section whose keys are all commented out
        if (!value.IsMap())
          fail(key, mark_of(value, key_node), "expected a mapping (a section of keys), got " + describe(value));
        load_mapping(value, key);
      } else {
        load_field(*item, value, mark_of(value, key_node));
        set_.push_back({key, key_node.Mark().line + 1, key_node.Mark().column + 1});
      }
    }
  }

  static YAML::Mark mark_of(const YAML::Node& value, const YAML::Node& key_node) {
    // A null value's mark points past it, at the next line; the key is where to look then.
    const YAML::Mark mark = value.Mark();
    return value.IsNull() || mark.is_null() || mark.line < 0 ? key_node.Mark() : mark;
  }

  void load_field(const ConfigItem& item, const YAML::Node& value, const YAML::Mark& mark) {
    const std::string& key = item.key;
    if (auto* const* flag = std::get_if<bool*>(&item.ref)) {
      const std::string text = is_plain_scalar(value) ? lower(value.Scalar()) : "";
      if (text == "true" || text == "yes" || text == "on") {
        **flag = true;
      } else if (text == "false" || text == "no" || text == "off") {
        **flag = false;
      } else {
        fail(key, mark, "expected true or false, got " + describe(value));
      }
    } else if (auto* const* integer = std::get_if<int*>(&item.ref)) {
      long long parsed = 0;
      const Parsed result = is_plain_scalar(value) ? parse_number(value.Scalar(), parsed) : Parsed::kNotANumber;
      if (result == Parsed::kNotANumber) fail(key, mark, "expected an integer, got " + describe(value));
      if (result == Parsed::kTooLarge || parsed < std::numeric_limits<int>::min() ||
          parsed > std::numeric_limits<int>::max())
        fail(key, mark, "out of range: got " + value.Scalar() + ", must be " + limits_text(item.limits));
      **integer = static_cast<int>(parsed);
    } else if (auto* const* number = std::get_if<double*>(&item.ref)) {
      double parsed = 0.0;
      const Parsed result = is_plain_scalar(value) ? parse_number(value.Scalar(), parsed) : Parsed::kNotANumber;
      if (result == Parsed::kNotANumber) fail(key, mark, "expected a number, got " + describe(value));
      if (result == Parsed::kTooLarge)
        fail(key, mark, "out of range: got " + value.Scalar() + ", must be " + limits_text(item.limits));
      **number = parsed;
    } else if (const auto* slot = std::get_if<EnumSlot>(&item.ref)) {
      std::string allowed;
      for (const auto name : slot->names) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
      if (!value.IsScalar()) fail(key, mark, "expected one of " + allowed + ", got " + describe(value));
      const auto index = find_name(slot->names, value.Scalar());
      if (!index) fail(key, mark, "unknown value '" + value.Scalar() + "' (allowed: " + allowed + ")");
      slot->set(*index);
    }
    if (auto problem = range_problem(item)) fail(key, mark, *problem);
  }

  // " (did you mean 'x'?)" for a near miss among the section's keys, or the same name in another
  // section; otherwise the keys the section does have.
  std::string suggestion(const std::string& key, const std::string& name) const {
    const std::string parent = parent_key(key);
    const ConfigItem* nearest = nullptr;
    std::size_t best = std::numeric_limits<std::size_t>::max();
    std::vector<std::string> siblings, elsewhere;
    for (const auto& item : items_) {
      if (parent_key(item.key) == parent) {
        siblings.push_back(item.name);
        const std::size_t d = edit_distance(lower(name), item.name);
        if (d < best) {
          best = d;
          nearest = &item;
        }
      } else if (item.name == name) {
        elsewhere.push_back(item.key);
      }
    }
    if (nearest != nullptr && (best <= 2 || best * 3 <= name.size()))
      return " (did you mean '" + nearest->key + "'?)";
    if (!elsewhere.empty()) {
      std::string text = " (did you mean ";
      for (std::size_t i = 0; i < elsewhere.size(); ++i) text += (i ? " or '" : "'") + elsewhere[i] + "'";
      return text + "?)";
    }
    std::string text = parent.empty() ? " (known sections: " : " (keys of '" + parent + "': ";
    for (std::size_t i = 0; i < siblings.size(); ++i) text += (i ? ", " : "") + siblings[i];
    return text + ")";
  }

  const std::vector<ConfigItem>& items_;
  const std::string& source_;
  std::vector<SetKey> set_;
};

// One layer onto `config` (unchanged on error); records where each key came from.
std::vector<std::string> apply_layer(SlamConfig& config, const std::string& text, const std::string& source,
                                     int layer, Origins& origins) {
  SlamConfig work = config;
  const auto items = config_items(work);
  const auto set = LayerLoader(items, source).load(text);
  config = work;
  std::vector<std::string> keys;
  for (const auto& s : set) {
    origins[s.key] = Origin{layer, source, s.line, s.column};
    keys.push_back(s.key);
  }
  return keys;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", std::string("cannot open the file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path, "", "cannot read the file");
  return text.str();
}

}  // namespace
}  // namespace config_detail

std::vector<std::string> apply_yaml(SlamConfig& config, const std::string& yaml_text,
                                    const std::string& source_name) {
  SlamConfig work = config;
  config_detail::Origins origins;
  auto keys = config_detail::apply_layer(work, yaml_text, source_name, 0, origins);
  config_detail::validate_layers(work, origins, source_name, "the base config");
  config = work;
  return keys;
}

std::vector<std::string> apply_yaml_file(SlamConfig& config, const std::string& path) {
  return apply_yaml(config, config_detail::read_text(path), path);
}

SlamConfig load_config(const std::string& path) { return load_config_layers({path}); }

SlamConfig load_config_layers(const std::vector<std::string>& paths) {
  SlamConfig config;
  config_detail::Origins origins;
  for (std::size_t i = 0; i < paths.size(); ++i)
    config_detail::apply_layer(config, config_detail::read_text(paths[i]), paths[i], static_cast<int>(i), origins);
  config_detail::validate_layers(config, origins, paths.empty() ? "defaults" : paths.back(), "defaults");
  return config;
}

}  // namespace artslam
