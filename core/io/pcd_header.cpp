#include "core/io/pcd_header.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/io/io_error.hpp"

namespace artslam {

std::uint8_t pcd_field_datatype(char type, int size) {
  switch (type) {
    case 'F': return size == 4 ? 7 : size == 8 ? 8 : 0;
    case 'U': return size == 1 ? 2 : size == 2 ? 4 : size == 4 ? 6 : 0;
    case 'I': return size == 1 ? 1 : size == 2 ? 3 : size == 4 ? 5 : 0;
    default: return 0;
  }
}

std::size_t PcdHeader::point_bytes() const {
  std::size_t bytes = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) bytes += static_cast<std::size_t>(sizes[i] * counts[i]);
  return bytes;
}

namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

std::size_t to_count(const std::filesystem::path& file, std::size_t line, const std::string& key,
                     const std::string& text) {
  std::size_t pos = 0;
  long long v = -1;
  try {
    v = std::stoll(text, &pos);
  } catch (...) {
  }
  if (pos != text.size() || v < 0) throw IoError(file, line, key + " must be a non-negative integer, not '" + text + "'");
  return static_cast<std::size_t>(v);
}

}  // namespace

namespace {

// PCL reads what it can of an ascii body and ignores the rest: a line short of values, a word that is not a
// number or lines past POINTS would make a cloud quietly different from the file. Every line is checked.
void check_ascii_body(std::istream& in, const PcdHeader& h, std::size_t values_per_point, std::size_t data_line,
                      const std::filesystem::path& file) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  std::size_t points = 0, line_no = data_line;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (points == h.points)
      throw IoError(file, line_no, "data past the header's POINTS (" + std::to_string(h.points) + ")");
    if (t.size() != values_per_point)
      throw IoError(file, line_no, std::to_string(t.size()) + " values; the header's FIELDS and COUNT need " +
                                       std::to_string(values_per_point));
    for (const auto& v : t) {
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (end != v.c_str() + v.size()) throw IoError(file, line_no, "'" + v.substr(0, 32) + "' is not a number");
    }
    ++points;
  }
  if (points < h.points)
    throw IoError(file, "truncated: " + std::to_string(points) + " data lines, the header's POINTS is " +
                            std::to_string(h.points));
}

}  // namespace

PcdHeader check_pcd_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open PCD file");
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(file, ec);
  if (ec) throw IoError(file, ec.message());
  return check_pcd_stream(in, file_bytes, file);
}

PcdHeader check_pcd_stream(std::istream& in, std::uint64_t file_bytes, const std::filesystem::path& file) {
  PcdHeader h;
  bool have_fields = false, have_size = false, have_type = false, have_width = false, have_points = false;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no > 64) break;  // a PCD header is a dozen lines
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& key = t[0];
    const std::vector<std::string> values(t.begin() + 1, t.end());
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      h.fields = values;
      have_fields = !values.empty();
    } else if (key == "SIZE") {
      for (const auto& v : values) {
        const auto s = to_count(file, line_no, "SIZE", v);
        if (s != 1 && s != 2 && s != 4 && s != 8) throw IoError(file, line_no, "SIZE " + v + " is not 1, 2, 4 or 8");
        h.sizes.push_back(static_cast<int>(s));
      }
      have_size = true;
    } else if (key == "TYPE") {
      for (const auto& v : values) {
        if (v != "F" && v != "I" && v != "U") throw IoError(file, line_no, "TYPE '" + v + "' is not F, I or U");
        h.types.push_back(v[0]);
      }
      have_type = true;
    } else if (key == "COUNT") {
      for (const auto& v : values) {
        const auto c = to_count(file, line_no, "COUNT", v);
        if (c == 0 || c > 4096) throw IoError(file, line_no, "COUNT " + v + " is out of range");
        h.counts.push_back(static_cast<int>(c));
      }
    } else if (key == "WIDTH" && values.size() == 1) {
      h.width = to_count(file, line_no, "WIDTH", values[0]);
      have_width = true;
    } else if (key == "HEIGHT" && values.size() == 1) {
      h.height = to_count(file, line_no, "HEIGHT", values[0]);
    } else if (key == "POINTS" && values.size() == 1) {
      h.points = to_count(file, line_no, "POINTS", values[0]);
      have_points = true;
    } else if (key == "DATA" && values.size() == 1) {
      h.data = values[0];
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        throw IoError(file, line_no, "DATA '" + h.data + "' is not ascii, binary or binary_compressed");
      h.data_offset = static_cast<std::size_t>(in.tellg());
      break;
    } else {
      throw IoError(file, line_no, "not a PCD header line: '" + line.substr(0, 60) + "'");
    }
  }
  if (h.data.empty()) throw IoError(file, "not a PCD file: no DATA line in the header");
  if (!have_fields || !have_size || !have_type || !have_width || !have_points)
    throw IoError(file, "PCD header lacks one of FIELDS, SIZE, TYPE, WIDTH, POINTS");
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() || h.counts.size() != h.fields.size())
    throw IoError(file, "PCD header: FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  if (h.width * h.height != h.points)
    throw IoError(file, "PCD header: WIDTH x HEIGHT (" + std::to_string(h.width * h.height) + ") differs from POINTS (" +
                            std::to_string(h.points) + ")");

  // Bounds before anything is allocated from the header's numbers (uploads are untrusted): every value
  // takes at least two bytes in ascii, so an honest header never declares more values than body bytes.
  std::size_t values_per_point = 0;
  for (int c : h.counts) values_per_point += static_cast<std::size_t>(c);
  const std::uint64_t body_bytes = file_bytes > h.data_offset ? file_bytes - h.data_offset : 0;
  if (h.points > 0 && values_per_point > 0 && h.points > body_bytes / values_per_point)
    throw IoError(file, "truncated: the header declares " + std::to_string(h.points) + " points of " +
                            std::to_string(values_per_point) + " values, the body has " +
                            std::to_string(body_bytes) + " bytes");
  const std::size_t body = h.points * h.point_bytes();
  if (h.data == "binary" && file_bytes < h.data_offset + body)
    throw IoError(file, "truncated: the binary body needs " + std::to_string(body) + " bytes, the file has " +
                            std::to_string(file_bytes - h.data_offset));
  if (h.data == "binary_compressed") {
    std::uint32_t sizes[2] = {0, 0};
    in.seekg(static_cast<std::streamoff>(h.data_offset));
    in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    if (!in) throw IoError(file, "truncated: binary_compressed body has no size header");
    if (sizes[1] != body)
      throw IoError(file, "binary_compressed body unpacks to " + std::to_string(sizes[1]) + " bytes, the header needs " +
                              std::to_string(body));
    if (file_bytes < h.data_offset + 8 + sizes[0])
      throw IoError(file, "truncated: the compressed body needs " + std::to_string(sizes[0]) + " bytes, the file has " +
                              std::to_string(file_bytes - h.data_offset - 8));
  }
  if (h.data == "ascii") check_ascii_body(in, h, values_per_point, line_no, file);
  return h;
}

}  // namespace artslam
