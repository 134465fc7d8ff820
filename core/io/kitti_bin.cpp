#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"

namespace artslam {

namespace {
constexpr std::size_t kBytesPerPoint = 16;
static_assert(sizeof(float) == 4, "KITTI .bin is float32");
}  // namespace

namespace {

// Float32 records to a cloud (with one time per record when `times` is given); non-finite points dropped and
// counted.
PointCloudPtr cloud_from_records(const float* raw, std::size_t n, CloudReadReport* report,
                                 const float* times = nullptr) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->reserve(n);
  if (times) cloud->time.reserve(n);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &raw[4 * i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      ++dropped;
      continue;
    }
    cloud->points.emplace_back(p[0], p[1], p[2]);
    cloud->intensity.push_back(std::isfinite(p[3]) ? p[3] : 0.f);
    if (times) cloud->time.push_back(std::isfinite(times[i]) ? times[i] : 0.f);
  }
  if (report) *report = {n, dropped, std::nullopt};
  return cloud;
}

std::string size_error(std::uint64_t bytes) {
  return "size " + std::to_string(bytes) + " bytes is not a multiple of 16 (float32 x y z reflectance per point): "
         "truncated or not a KITTI .bin";
}

// A KITTI scan's float32 records.
std::vector<float> read_records(const std::filesystem::path& file) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(file, ec);
  if (ec) throw IoError(file, "cannot read KITTI scan: " + ec.message());
  if (bytes % kBytesPerPoint != 0) throw IoError(file, size_error(bytes));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open KITTI scan");
  std::vector<float> raw(bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw IoError(file, "read failed after " + std::to_string(in.gcount()) + " bytes");
  return raw;
}

}  // namespace

PointCloudPtr read_kitti_bin(const std::filesystem::path& file, CloudReadReport* report) {
  const std::vector<float> raw = read_records(file);
  return cloud_from_records(raw.data(), raw.size() / 4, report);
}

PointCloudPtr read_kitti_bin(const std::filesystem::path& file, const std::filesystem::path& times,
                             CloudReadReport* report) {
  const std::vector<float> raw = read_records(file);
  const std::size_t n = raw.size() / 4;
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(times, ec);
  if (ec) throw IoError(times, "cannot read point times: " + ec.message());
  if (bytes != n * sizeof(float))
    throw IoError(times, "size " + std::to_string(bytes) + " bytes is not one float32 time for each of the " +
                             std::to_string(n) + " points of " + file.string());
  std::vector<float> t(n);
  std::ifstream in(times, std::ios::binary);
  in.read(reinterpret_cast<char*>(t.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw IoError(times, "read failed after " + std::to_string(in.gcount()) + " bytes");
  return cloud_from_records(raw.data(), n, report, t.data());
}

void write_point_times(const std::filesystem::path& file, const PointCloud& cloud) {
  std::vector<float> t = cloud.time;
  t.resize(cloud.size(), 0.f);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(file, "cannot create file");
  out.write(reinterpret_cast<const char*>(t.data()), static_cast<std::streamsize>(t.size() * sizeof(float)));
  if (!out) throw IoError(file, "write failed");
}

PointCloudPtr parse_kitti_bin(std::string_view bytes, const std::string& name, CloudReadReport* report) {
  if (bytes.size() % kBytesPerPoint != 0) throw IoError(name, size_error(bytes.size()));
  std::vector<float> raw(bytes.size() / sizeof(float));  // copied: the body need not be float-aligned
  if (!bytes.empty()) std::memcpy(raw.data(), bytes.data(), bytes.size());
  return cloud_from_records(raw.data(), bytes.size() / kBytesPerPoint, report);
}

std::string kitti_bin_bytes(const PointCloud& cloud) {
  std::string bytes(kBytesPerPoint * cloud.size(), '\0');
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float rec[4] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                          cloud.has_intensity() ? cloud.intensity[i] : 0.f};
    std::memcpy(bytes.data() + kBytesPerPoint * i, rec, kBytesPerPoint);
  }
  return bytes;
}

void write_kitti_bin(const std::filesystem::path& file, const PointCloud& cloud) {
  const std::string bytes = kitti_bin_bytes(cloud);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(file, "cannot create file");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw IoError(file, "write failed");
}

}  // namespace artslam
