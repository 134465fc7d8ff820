#include "api/scan_codec.hpp"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstring>
#include <stdexcept>
#include <unordered_set>
#include <vector>

#include "core/io/io_error.hpp"

namespace artslam::api {

namespace {

// Header: magic, version, flags, points, quantum, payload size (little endian).
constexpr char kMagic[4] = {'A', 'S', 'C', '1'};
constexpr std::size_t kHeader = 4 + 1 + 1 + 2 + 4 + 8 + 8;
constexpr std::uint8_t kIntensity = 1, kTime = 2, kPalette = 4;  // kPalette: intensity as an index into ≤ 256 values
constexpr std::uint32_t kMaxPoints = 1u << 26;  // 67 M points: far beyond any scan

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the project builds for little-endian machines only (DESIGN §5)
  out.append(b, sizeof(T));
}

template <class T>
T get(std::string_view in, std::size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}

void varint(std::uint64_t v, std::vector<std::uint8_t>& out) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

std::uint64_t zigzag(std::int64_t v) { return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63); }
std::int64_t unzigzag(std::uint64_t v) { return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1); }

// A float per point as four byte planes (plane b holds byte b of every value): zstd finds the repeats.
void planes(const std::vector<float>& values, std::vector<std::uint8_t>& out) {
  const std::size_t n = values.size(), at = out.size();
  out.resize(at + 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t b[4];
    std::memcpy(b, &values[i], 4);
    for (int k = 0; k < 4; ++k) out[at + k * n + i] = b[k];
  }
}

// The distinct values of `values` when there are at most 256 (sensors' 8-bit intensities, however scaled).
std::optional<std::vector<float>> palette_of(const std::vector<float>& values) {
  std::unordered_set<std::uint32_t> seen;
  for (const float v : values) {
    std::uint32_t b;
    std::memcpy(&b, &v, 4);
    if (seen.insert(b).second && seen.size() > 256) return std::nullopt;
  }
  std::vector<std::uint32_t> bits(seen.begin(), seen.end());
  std::sort(bits.begin(), bits.end());
  std::vector<float> out(bits.size());
  std::memcpy(out.data(), bits.data(), 4 * bits.size());
  return out;
}

}  // namespace

std::string encode_compact_scan(const PointCloud& cloud, const CompactScanOptions& options) {
  if (!(options.quantum >= 1e-6 && options.quantum <= 0.1))
    throw std::invalid_argument("compact scan: quantum " + std::to_string(options.quantum) + " m is outside [1e-6, 0.1]");
  if (cloud.size() > kMaxPoints) throw std::invalid_argument("compact scan: more than 2^26 points");
  const bool intensity = cloud.has_intensity(), time = cloud.has_time();
  std::vector<std::uint8_t> payload;
  payload.reserve(cloud.size() * 8);
  std::int64_t prev[3] = {0, 0, 0};
  for (const auto& p : cloud.points)
    for (int a = 0; a < 3; ++a) {
      const double q = std::round(static_cast<double>(p[a]) / options.quantum);
      if (!std::isfinite(q) || std::abs(q) > 2147483647.0)
        throw std::invalid_argument("compact scan: a coordinate is not finite or too far for the quantum");
      const auto v = static_cast<std::int64_t>(q);
      varint(zigzag(v - prev[a]), payload);
      prev[a] = v;
    }
  const auto palette = intensity ? palette_of(cloud.intensity) : std::nullopt;
  if (palette) {
    // Exact: each intensity is one of the palette's values, sent once each (bit patterns, sorted).
    payload.push_back(static_cast<std::uint8_t>(palette->size() - 1));
    const std::size_t at = payload.size();
    payload.resize(at + 4 * palette->size());
    std::memcpy(payload.data() + at, palette->data(), 4 * palette->size());
    std::vector<std::uint32_t> bits(palette->size());
    std::memcpy(bits.data(), palette->data(), 4 * bits.size());
    for (const float v : cloud.intensity) {
      std::uint32_t b;
      std::memcpy(&b, &v, 4);
      payload.push_back(static_cast<std::uint8_t>(std::lower_bound(bits.begin(), bits.end(), b) - bits.begin()));
    }
  } else if (intensity) {
    planes(cloud.intensity, payload);
  }
  if (time) planes(cloud.time, payload);

  std::string out;
  out.append(kMagic, 4);
  put<std::uint8_t>(out, 1);
  put<std::uint8_t>(out, static_cast<std::uint8_t>((intensity ? kIntensity : 0) | (time ? kTime : 0) | (palette ? kPalette : 0)));
  put<std::uint16_t>(out, 0);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(cloud.size()));
  put<double>(out, options.quantum);
  put<std::uint64_t>(out, payload.size());
  const std::size_t at = out.size();
  out.resize(at + ZSTD_compressBound(payload.size()));
  const std::size_t n = ZSTD_compress(out.data() + at, out.size() - at, payload.data(), payload.size(), options.zstd_level);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("compact scan: zstd: ") + ZSTD_getErrorName(n));
  out.resize(at + n);
  return out;
}

PointCloudPtr decode_compact_scan(std::string_view body, const std::string& name) {
  if (body.size() < kHeader || std::memcmp(body.data(), kMagic, 4) != 0)
    throw IoError(name, "not a compact scan (application/x-artslam-scan starts with ASC1 and a 28-byte header)");
  if (body[4] != 1) throw IoError(name, "compact scan version " + std::to_string(int(body[4])) + " (this server reads 1)");
  const auto flags = static_cast<std::uint8_t>(body[5]);
  const auto n = get<std::uint32_t>(body, 8);
  const auto quantum = get<double>(body, 12);
  const auto size = get<std::uint64_t>(body, 20);
  if (flags & ~(kIntensity | kTime | kPalette) || ((flags & kPalette) && !(flags & kIntensity)))
    throw IoError(name, "compact scan: unknown flags");
  if (n > kMaxPoints) throw IoError(name, "compact scan: " + std::to_string(n) + " points, more than 2^26");
  if (!(quantum >= 1e-6 && quantum <= 0.1)) throw IoError(name, "compact scan: quantum outside [1e-6, 0.1] m");
  const bool intensity = flags & kIntensity, time = flags & kTime, palette = flags & kPalette;
  // What follows the coordinates: the palette (at least a count and one value) and an index a point, or floats.
  const std::uint64_t floats = (intensity ? (palette ? 1ull * n : 4ull * n) : 0) + (time ? 4ull * n : 0);
  const std::uint64_t table = palette ? 1 + 4 : 0;
  if (size < 3ull * n + floats + table || size > 30ull * n + floats + table + 4 * 255)
    throw IoError(name, "compact scan: a payload of " + std::to_string(size) + " bytes cannot hold " + std::to_string(n) + " points");
  const std::string_view frame = body.substr(kHeader);
  if (ZSTD_getFrameContentSize(frame.data(), frame.size()) != size)
    throw IoError(name, "compact scan: its zstd frame does not hold the " + std::to_string(size) + " bytes the header says");
  std::vector<std::uint8_t> payload(size);
  const std::size_t got = ZSTD_decompress(payload.data(), payload.size(), frame.data(), frame.size());
  if (ZSTD_isError(got) || got != size)
    throw IoError(name, std::string("compact scan: zstd: ") + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short"));

  auto cloud = std::make_shared<PointCloud>();
  cloud->points.resize(n);
  std::size_t p = 0;
  const auto need = [&](std::uint64_t bytes, const char* what) {
    if (size - p < bytes) throw IoError(name, std::string("compact scan: cut short in its ") + what);
  };
  std::uint64_t prev[3] = {0, 0, 0};  // unsigned: a damaged body's gaps wrap instead of overflowing
  for (std::uint32_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      std::uint64_t v = 0;
      for (int shift = 0;; shift += 7) {
        if (p >= size || shift > 63) throw IoError(name, "compact scan: point " + std::to_string(i) + " is cut short");
        const std::uint8_t b = payload[p++];
        v |= std::uint64_t{b & 0x7fu} << shift;
        if (!(b & 0x80)) break;
      }
      prev[a] += static_cast<std::uint64_t>(unzigzag(v));
      const double x = static_cast<double>(static_cast<std::int64_t>(prev[a])) * quantum;
      if (!(std::abs(x) < 1e7)) throw IoError(name, "compact scan: point " + std::to_string(i) + " lies beyond 10^7 m");
      cloud->points[i][a] = static_cast<float>(x);
    }
  const auto unplane = [&](std::vector<float>& values, const char* what) {
    need(4ull * n, what);
    values.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      std::uint8_t b[4];
      for (int k = 0; k < 4; ++k) b[k] = payload[p + k * std::size_t{n} + i];
      std::memcpy(&values[i], b, 4);
    }
    p += 4ull * n;
  };
  if (palette) {
    need(1, "intensity palette");
    const std::size_t k = std::size_t{payload[p++]} + 1;
    need(4 * k + n, "intensity palette");
    std::vector<float> values(k);
    std::memcpy(values.data(), payload.data() + p, 4 * k);
    p += 4 * k;
    cloud->intensity.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::size_t index = payload[p++];
      if (index >= k) throw IoError(name, "compact scan: point " + std::to_string(i) + "'s intensity is beyond the palette");
      cloud->intensity[i] = values[index];
    }
  } else if (intensity) {
    unplane(cloud->intensity, "intensities");
  }
  if (time) unplane(cloud->time, "times");
  if (p != size) throw IoError(name, "compact scan: " + std::to_string(size - p) + " bytes left over after its points");
  return cloud;
}

}  // namespace artslam::api
