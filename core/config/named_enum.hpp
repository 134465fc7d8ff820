#pragma once
#include <cctype>
#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace artslam {

// An enum whose values are 0..n-1 and whose names come from an `enum_names(E)` overload found by
// ADL. Config files spell the values by name; one name table per enum serves parsing and printing.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { enum_names(e) } -> std::convertible_to<std::span<const std::string_view>>;
};

template <NamedEnum E>
std::span<const std::string_view> names_of() {
  return enum_names(E{});
}

template <NamedEnum E>
std::string_view to_string(E value) {
  const auto names = names_of<E>();
  const auto index = static_cast<std::size_t>(value);
  return index < names.size() ? names[index] : std::string_view{"<invalid>"};
}

// "a, b, c": the list an error message shows when a name is not one of them.
template <NamedEnum E>
std::string allowed_names() {
  std::string out;
  for (const auto name : names_of<E>()) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

// Index of `text` among lower-case `names`, compared case-insensitively so the paper's spelling
// (VOXELGRID, RADIUS) is accepted too.
inline std::optional<std::size_t> find_name(std::span<const std::string_view> names, std::string_view text) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto name = names[i];
    if (name.size() != text.size()) continue;
    bool same = true;
    for (std::size_t c = 0; c < name.size() && same; ++c)
      same = std::tolower(static_cast<unsigned char>(text[c])) == static_cast<unsigned char>(name[c]);
    if (same) return i;
  }
  return std::nullopt;
}

template <NamedEnum E>
std::optional<E> enum_from_string(std::string_view text) {
  if (const auto index = find_name(names_of<E>(), text)) return static_cast<E>(*index);
  return std::nullopt;
}

// Throws std::invalid_argument listing the allowed names.
template <NamedEnum E>
E parse_enum(std::string_view text) {
  if (auto value = enum_from_string<E>(text)) return *value;
  throw std::invalid_argument("unknown value '" + std::string(text) + "' (allowed: " + allowed_names<E>() + ")");
}

}  // namespace artslam
