#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artslam {

// Whitespace-separated numbers of one line. Returns nullopt if any token is not a number
// (std::from_chars: locale-independent, no silent partial parses).
std::optional<std::vector<double>> parse_numbers(std::string_view line);

// The lines of a text, without trailing '\r' (a final line break ends the last line, it starts none).
std::vector<std::string> split_lines(std::string_view text);
// A whole file's bytes. Throws IoError if it cannot be read.
std::string read_bytes(const std::filesystem::path& file);
// The lines of a text file, as split_lines. Throws IoError if the file cannot be read.
std::vector<std::string> read_lines(const std::filesystem::path& file);

bool is_blank(std::string_view line);

// "YYYY-MM-DD HH:MM:SS.fffffffff" (KITTI raw timestamps, local time) to seconds since 1970-01-01
// in that same clock; only differences between stamps are meaningful. nullopt if malformed.
std::optional<double> parse_kitti_datetime(std::string_view text);

}  // namespace artslam
