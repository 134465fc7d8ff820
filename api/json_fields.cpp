#include "api/json_fields.hpp"

#include <cmath>
#include <stdexcept>

namespace artslam::api::json_fields {

namespace {
[[noreturn]] void fail(const std::string& what, const char* key, const std::string& why) {
  throw std::invalid_argument(what + ": field '" + key + "' " + why);
}
const nlohmann::json* find(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it == j.end() || it->is_null() ? nullptr : &*it;
}
}  // namespace

void require_object(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) throw std::invalid_argument(what + ": expected a JSON object, got " + j.type_name());
}

std::optional<double> optional_number(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto* v = find(j, key);
  if (!v) return std::nullopt;
  if (!v->is_number()) fail(what, key, "is not a number");
  const double d = v->get<double>();
  if (!std::isfinite(d)) fail(what, key, "is not finite");
  return d;
}

double number(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto v = optional_number(j, key, what);
  if (!v) fail(what, key, "is missing");
  return *v;
}

std::optional<std::uint64_t> optional_count(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto* v = find(j, key);
  if (!v) return std::nullopt;
  if (!v->is_number_unsigned() && !(v->is_number_integer() && v->get<std::int64_t>() >= 0))
    fail(what, key, "is not a non-negative integer");
  return v->get<std::uint64_t>();
}

std::uint64_t count(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto v = optional_count(j, key, what);
  if (!v) fail(what, key, "is missing");
  return *v;
}

std::optional<std::string> optional_text(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto* v = find(j, key);
  if (!v) return std::nullopt;
  if (!v->is_string()) fail(what, key, "is not a string");
  return v->get<std::string>();
}

std::string text(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto v = optional_text(j, key, what);
  if (!v) fail(what, key, "is missing");
  return *v;
}

std::optional<bool> optional_flag(const nlohmann::json& j, const char* key, const std::string& what) {
  const auto* v = find(j, key);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) fail(what, key, "is not true or false");
  return v->get<bool>();
}

std::vector<double> numbers(const nlohmann::json& j, const char* key, std::size_t n, const std::string& what) {
  const auto* v = find(j, key);
  if (!v) fail(what, key, "is missing");
  if (!v->is_array() || v->size() != n) fail(what, key, "must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const auto& e : *v) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) fail(what, key, "holds a value that is not a finite number");
    out.push_back(e.get<double>());
  }
  return out;
}

}  // namespace artslam::api::json_fields
