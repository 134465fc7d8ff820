// The one translation unit that includes PCL's I/O headers (they are slow to compile).
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"
#include "core/io/pcd_header.hpp"
#include "core/io/point_times.hpp"

namespace artslam {

namespace {

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& blob, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (const auto& f : blob.fields)
      if (f.name == name) return &f;
  return nullptr;
}

double read_value(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::nan("");
  }
}

std::size_t field_size(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 4;
  }
}

// PCL's generic blob to our cloud; coordinates may be float32 or float64.
PointCloudPtr from_blob(const std::filesystem::path& file, const pcl::PCLPointCloud2& blob, CloudReadReport* report) {
  const auto* fx = find_field(blob, {"x"});
  const auto* fy = find_field(blob, {"y"});
  const auto* fz = find_field(blob, {"z"});
  if (!fx || !fy || !fz) throw IoError(file, "cloud has no x, y, z fields");
  for (const auto* f : {fx, fy, fz})
    if (f->datatype != pcl::PCLPointField::FLOAT32 && f->datatype != pcl::PCLPointField::FLOAT64)
      throw IoError(file, "field '" + f->name + "' must be float32 or float64");
  const auto* fi = find_field(blob, {"intensity", "reflectance", "i", "remission"});
  std::vector<NamedField> named;
  for (const auto& f : blob.fields) named.push_back({f.name, f.datatype});
  const PointTimeSpec time_spec = find_point_time_field(named);
  const auto* ft = time_spec.kind == PointTimeField::kNone ? nullptr : &blob.fields[time_spec.field];
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step)
    throw IoError(file, "data holds " + std::to_string(blob.data.size()) + " bytes, " +
                            std::to_string(n) + " points need " + std::to_string(n * blob.point_step));
  for (const auto* f : {fx, fy, fz, fi, ft})
    if (f && f->offset + field_size(f->datatype) > blob.point_step)
      throw IoError(file, "field '" + f->name + "' lies outside the point record");

  auto cloud = std::make_shared<PointCloud>();
  cloud->reserve(n, fi != nullptr);
  if (ft) cloud->time.reserve(n);
  std::vector<double> absolute;  // absolute times, made relative to their earliest below
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = blob.data.data() + i * blob.point_step;
    const double x = read_value(rec + fx->offset, fx->datatype);
    const double y = read_value(rec + fy->offset, fy->datatype);
    const double z = read_value(rec + fz->offset, fz->datatype);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++dropped;
      continue;
    }
    cloud->points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    if (fi) {
      const double v = read_value(rec + fi->offset, fi->datatype);
      cloud->intensity.push_back(std::isfinite(v) ? static_cast<float>(v) : 0.f);
    }
    if (ft) {
      const double t = point_time_seconds(time_spec.kind, read_value(rec + ft->offset, ft->datatype));
      if (is_absolute(time_spec.kind)) absolute.push_back(t);
      else cloud->time.push_back(std::isfinite(t) ? static_cast<float>(t) : 0.f);
    }
  }
  std::optional<double> origin;
  if (!absolute.empty()) {
    for (const double t : absolute)
      if (std::isfinite(t) && (!origin || t < *origin)) origin = t;
    for (const double t : absolute) cloud->time.push_back(std::isfinite(t) ? static_cast<float>(t - *origin) : 0.f);
  }
  if (report) *report = {n, dropped, origin};
  return cloud;
}

pcl::PCLPointCloud2 to_blob(const PointCloud& cloud) {
  pcl::PCLPointCloud2 blob;
  const char* names[] = {"x", "y", "z", "intensity", "time"};
  const std::uint32_t fields = cloud.has_time() ? 5 : 4;
  for (std::uint32_t k = 0; k < fields; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    blob.fields.push_back(f);
  }
  blob.point_step = 4 * fields;
  blob.width = static_cast<std::uint32_t>(cloud.size());
  blob.height = 1;
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = true;
  blob.data.resize(static_cast<std::size_t>(blob.row_step));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float rec[5] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                          cloud.has_intensity() ? cloud.intensity[i] : 0.f, cloud.has_time() ? cloud.time[i] : 0.f};
    std::memcpy(blob.data.data() + blob.point_step * i, rec, blob.point_step);
  }
  return blob;
}

void require_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw IoError(file, "no such file");
}

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// PCL's readers throw standard exceptions on some malformed headers (std::out_of_range from a key without a
// value, found by tests/fuzz/fuzz_clouds): every reader here reports an IoError instead.
template <class F>
auto pcl_read(const std::filesystem::path& name, const char* what, F&& read) {
  try {
    return read();
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(name, std::string(what) + " (" + e.what() + ")");
  }
}

}  // namespace

PointCloudPtr read_pcd(const std::filesystem::path& file, CloudReadReport* report) {
  // A file gets the checks of an upload: PCL's file reader trusts sizes the bytes do not back.
  require_file(file);
  return parse_pcd(read_bytes(file), file.string(), report);
}

PointCloudPtr parse_pcd(std::string_view bytes, const std::string& name, CloudReadReport* report) {
  // Our header check first (PCL trusts the header), then PCL's stream header reader and memory body reader.
  std::istringstream in{std::string(bytes)};
  const PcdHeader checked = check_pcd_stream(in, bytes.size(), name);
  // PCL's header reader sees only the lines our check read (found by tests/fuzz/fuzz_clouds: a second DATA line
  // and a POINTS line after the first DATA had PCL's header reader allocate 5 GB before a byte of the body).
  in.str(std::string(bytes.substr(0, checked.data_offset)));
  in.clear();
  in.seekg(0);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  pcl::PCDReader reader;
  if (pcl_read(name, "not a readable PCD header",
               [&] { return reader.readHeader(in, blob, origin, orientation, version, data_type, data_idx); }) < 0)
    throw IoError(name, "not a readable PCD header");
  if (data_idx != checked.data_offset)
    throw IoError(name, "PCL reads this header otherwise than its lines say (the body would start at byte " +
                            std::to_string(data_idx) + ", not " + std::to_string(checked.data_offset) + ")");
  // PCL sizes its buffer from the header as *it* read it (which may differ from our check's reading of a
  // malformed one): bound that by the bytes there are before it allocates (found by tests/fuzz/fuzz_clouds: an
  // 890-byte header had it allocate 2 GB).
  const std::uint64_t need = std::uint64_t{blob.width} * blob.height * blob.point_step;
  const std::uint64_t body = bytes.size() - data_idx;
  if (data_type == 0 && std::uint64_t{blob.width} * blob.height > body)
    throw IoError(name, "truncated: the header declares more points than the ascii body has bytes");
  if (data_type == 1 && need > body) throw IoError(name, "truncated: the binary body is shorter than its header says");
  if (data_type == 2) {
    std::uint32_t sizes[2] = {0, 0};
    if (body < 8) throw IoError(name, "truncated: binary_compressed body has no size header");
    std::memcpy(sizes, bytes.data() + data_idx, sizeof sizes);
    // LZF expands at most ~100 times: a larger claim is not this body's.
    if (sizes[1] != need || sizes[0] > body - 8 || need > 128 * std::uint64_t{sizes[0]} + 1024)
      throw IoError(name, "binary_compressed body sizes do not match its header");
  }
  int rc = 0;
  if (data_type == 0) {
    in.str(std::string(bytes));  // the whole input again, for the body
    in.clear();
    in.seekg(data_idx);
    rc = pcl_read(name, "not a readable PCD body", [&] { return reader.readBodyASCII(in, blob, version); });
  } else {
    const std::size_t needed = data_type == 2 ? 8 : blob.data.size();
    if (bytes.size() - data_idx < needed) throw IoError(name, "truncated: the binary body is short");
    rc = pcl_read(name, "not a readable PCD body", [&] {
      return reader.readBodyBinary(reinterpret_cast<const unsigned char*>(bytes.data()), blob, version, data_type == 2,
                                   data_idx);
    });
  }
  if (rc < 0) throw IoError(name, "not a readable PCD body (bad values, or truncated data)");
  return from_blob(name, blob, report);
}

PointCloudPtr read_ply(const std::filesystem::path& file, CloudReadReport* report) {
  require_file(file);
  pcl::PCLPointCloud2 blob;
  pcl::PLYReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (pcl_read(file, "not a readable PLY file", [&] { return reader.read(file.string(), blob, origin, orientation, version); }) < 0)
    throw IoError(file, "not a readable PLY file (bad header, or truncated data)");
  return from_blob(file, blob, report);
}

void write_pcd(const std::filesystem::path& file, const PointCloud& cloud, PcdEncoding encoding) {
  const auto blob = to_blob(cloud);
  pcl::PCDWriter writer;
  int rc = 0;
  switch (encoding) {
    case PcdEncoding::kAscii: rc = writer.writeASCII(file.string(), blob, Eigen::Vector4f::Zero(),
                                                      Eigen::Quaternionf::Identity(), 8); break;
    case PcdEncoding::kBinary: rc = writer.writeBinary(file.string(), blob); break;
    case PcdEncoding::kBinaryCompressed: rc = writer.writeBinaryCompressed(file.string(), blob); break;
  }
  if (rc < 0) throw IoError(file, "cannot write PCD file");
}

void write_ply(const std::filesystem::path& file, const PointCloud& cloud, bool binary) {
  pcl::PLYWriter writer;
  if (writer.write(file.string(), to_blob(cloud), Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), binary,
                   false) < 0)
    throw IoError(file, "cannot write PLY file");
}

PointCloudPtr read_cloud(const std::filesystem::path& file, CloudReadReport* report) {
  const std::string ext = lower_extension(file);
  if (ext == ".bin") return read_kitti_bin(file, report);
  if (ext == ".pcd") return read_pcd(file, report);
  if (ext == ".ply") return read_ply(file, report);
  throw IoError(file, "unknown point cloud format '" + ext + "' (expected .bin, .pcd or .ply)");
}

std::size_t count_points(const std::filesystem::path& file) {
  require_file(file);
  const std::string ext = lower_extension(file);
  if (ext == ".bin") return std::filesystem::file_size(file) / 16;
  if (ext == ".pcd") return check_pcd_file(file).points;
  if (ext == ".ply") return read_ply(file)->size();
  throw IoError(file, "unknown point cloud format '" + ext + "'");
}

}  // namespace artslam
