#include "core/io/ply_double.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/io/io_error.hpp"

namespace artslam {

// The body is written and read as the host's bytes: little-endian on every platform we build for.
static_assert(std::endian::native == std::endian::little, "write_ply_double/read_ply_double assume little-endian");

void write_ply_double(const std::filesystem::path& file, const MapCloud& cloud,
                      const std::vector<std::string>& comments) {
  if (cloud.has_intensity() && cloud.intensity.size() != cloud.size())
    throw IoError(file, "cloud has " + std::to_string(cloud.size()) + " points but " +
                            std::to_string(cloud.intensity.size()) + " intensities");
  std::ofstream out(file, std::ios::binary);
  if (!out) throw IoError(file, "cannot create file");
  out << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) {
    std::string line = c;
    for (char& ch : line)
      if (ch == '\n' || ch == '\r') ch = ' ';  // a comment is one header line
    out << "comment " << line << '\n';
  }
  out << "element vertex " << cloud.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty float intensity\nend_header\n";
  constexpr std::size_t kRecord = 28, kChunk = 1 << 14;  // bounded buffer: the cloud is never copied whole
  std::vector<char> buffer(kRecord * kChunk);
  for (std::size_t begin = 0; begin < cloud.size(); begin += kChunk) {
    const std::size_t end = std::min(cloud.size(), begin + kChunk);
    char* p = buffer.data();
    for (std::size_t i = begin; i < end; ++i, p += kRecord) {
      std::memcpy(p, cloud.points[i].data(), 24);
      const float intensity = cloud.has_intensity() ? cloud.intensity[i] : 0.f;
      std::memcpy(p + 24, &intensity, 4);
    }
    out.write(buffer.data(), static_cast<std::streamsize>((end - begin) * kRecord));
  }
  if (!out) throw IoError(file, "write failed");
}

namespace {

struct Property {
  std::string name;
  std::size_t size = 0;
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  std::size_t offset = 0;
};

bool scalar_type(const std::string& t, Property& p) {
  static const struct { const char* names[2]; std::size_t size; char kind; } types[] = {
      {{"char", "int8"}, 1, 'i'},   {{"uchar", "uint8"}, 1, 'u'},   {{"short", "int16"}, 2, 'i'},
      {{"ushort", "uint16"}, 2, 'u'}, {{"int", "int32"}, 4, 'i'},   {{"uint", "uint32"}, 4, 'u'},
      {{"float", "float32"}, 4, 'f'}, {{"double", "float64"}, 8, 'f'}};
  for (const auto& type : types)
    if (t == type.names[0] || t == type.names[1]) {
      p.size = type.size;
      p.kind = type.kind;
      return true;
    }
  return false;
}

double value_of(const char* rec, const Property& p) {
  switch (p.kind) {
    case 'f':
      if (p.size == 8) { double v; std::memcpy(&v, rec + p.offset, 8); return v; }
      { float v; std::memcpy(&v, rec + p.offset, 4); return v; }
    case 'i': {
      std::int64_t v = 0;
      std::memcpy(&v, rec + p.offset, p.size);
      const int shift = static_cast<int>(64 - 8 * p.size);
      return static_cast<double>(static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << shift) >> shift);
    }
    default: {
      std::uint64_t v = 0;
      std::memcpy(&v, rec + p.offset, p.size);
      return static_cast<double>(v);
    }
  }
}

}  // namespace

PlyDouble read_ply_double(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open file");
  PlyDouble result;
  std::string line;
  std::size_t line_no = 0, vertices = 0, record = 0;
  std::vector<Property> props;
  bool in_vertex = false, seen_vertex = false, format_ok = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != "ply") throw IoError(file, 1, "not a PLY file (first line is not 'ply')");
      continue;
    }
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") break;
    if (key == "comment") {
      result.comments.push_back(line.size() > 8 ? line.substr(8) : "");
    } else if (key == "format") {
      std::string format;
      words >> format;
      if (format != "binary_little_endian")
        throw IoError(file, line_no, "format '" + format + "' not supported (binary_little_endian only)");
      format_ok = true;
    } else if (key == "element") {
      std::string name;
      long long count = -1;
      words >> name >> count;
      if (!seen_vertex && name != "vertex") throw IoError(file, line_no, "the first element must be 'vertex'");
      if (name == "vertex") {
        if (!words || count < 0) throw IoError(file, line_no, "bad vertex count");
        vertices = static_cast<std::size_t>(count);
      }
      in_vertex = name == "vertex";
      seen_vertex = true;
    } else if (key == "property") {
      if (!in_vertex) continue;  // a later element's: never read
      std::string type, name;
      words >> type >> name;
      Property p;
      if (type == "list") throw IoError(file, line_no, "list properties in 'vertex' are not supported");
      if (!scalar_type(type, p)) throw IoError(file, line_no, "unknown property type '" + type + "'");
      p.name = name;
      p.offset = record;
      record += p.size;
      props.push_back(p);
    } else if (key != "obj_info") {
      throw IoError(file, line_no, "unexpected header line '" + line + "'");
    }
  }
  if (!in) throw IoError(file, "header has no end_header line");
  if (!format_ok) throw IoError(file, "header has no format line");
  const auto find = [&](const char* name) -> const Property* {
    for (const auto& p : props)
      if (p.name == name) return &p;
    return nullptr;
  };
  const Property *px = find("x"), *py = find("y"), *pz = find("z"), *pi = find("intensity");
  if (!px || !py || !pz) throw IoError(file, "vertex has no x, y, z properties");

  const auto body = static_cast<std::size_t>(in.tellg());
  const std::size_t file_size = std::filesystem::file_size(file);
  if (vertices > (file_size - body) / record)
    throw IoError(file, "truncated: " + std::to_string(vertices) + " vertices need " +
                            std::to_string(vertices * record) + " bytes, the body has " +
                            std::to_string(file_size - body));
  result.cloud.points.resize(vertices);
  if (pi) result.cloud.intensity.resize(vertices);
  constexpr std::size_t kChunk = 1 << 14;
  std::vector<char> buffer(record * std::min(vertices, kChunk));
  for (std::size_t begin = 0; begin < vertices; begin += kChunk) {
    const std::size_t end = std::min(vertices, begin + kChunk);
    in.read(buffer.data(), static_cast<std::streamsize>((end - begin) * record));
    if (!in) throw IoError(file, "read failed at vertex " + std::to_string(begin));
    const char* rec = buffer.data();
    for (std::size_t i = begin; i < end; ++i, rec += record) {
      result.cloud.points[i] << value_of(rec, *px), value_of(rec, *py), value_of(rec, *pz);
      if (pi) result.cloud.intensity[i] = static_cast<float>(value_of(rec, *pi));
    }
  }
  return result;
}

}  // namespace artslam
