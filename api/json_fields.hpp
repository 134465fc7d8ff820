#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

// Reading fields of decoded JSON with errors that name the object and the field (internal to api/).

namespace artslam::api::json_fields {

void require_object(const nlohmann::json& j, const std::string& what);
double number(const nlohmann::json& j, const char* key, const std::string& what);  // required, finite
std::optional<double> optional_number(const nlohmann::json& j, const char* key, const std::string& what);
std::uint64_t count(const nlohmann::json& j, const char* key, const std::string& what);  // required, >= 0
std::optional<std::uint64_t> optional_count(const nlohmann::json& j, const char* key, const std::string& what);
std::string text(const nlohmann::json& j, const char* key, const std::string& what);  // required string
std::optional<std::string> optional_text(const nlohmann::json& j, const char* key, const std::string& what);
std::optional<bool> optional_flag(const nlohmann::json& j, const char* key, const std::string& what);
// A required array of `n` finite numbers.
std::vector<double> numbers(const nlohmann::json& j, const char* key, std::size_t n, const std::string& what);

}  // namespace artslam::api::json_fields
