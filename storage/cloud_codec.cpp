#include "storage/cloud_codec.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/util/radix_sort.hpp"
#include "storage/byte_io.hpp"
#include "storage/morton.hpp"
#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace {

constexpr std::uint8_t kMagic0 = 'A', kMagic1 = 'C', kVersion = 1, kExactVersion = 2;
constexpr std::uint8_t kHasIntensity = 1, kHasTime = 2;

int bit_width(std::uint64_t v) { return v == 0 ? 0 : 64 - std::countl_zero(v); }

[[noreturn]] void invalid(const std::string& why) { throw StoreError("cannot encode cloud: " + why, StoreErrc::kInvalid); }

// A channel (intensity, time) quantised to `bits` over [lo, hi].
struct Channel {
  float lo = 0, hi = 0;
  double step = 0;  // value of one level; 0 when the channel is constant
};

Channel make_channel(const std::vector<float>& values, int bits, const char* name) {
  Channel c;
  c.lo = std::numeric_limits<float>::max();
  c.hi = std::numeric_limits<float>::lowest();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) invalid(std::string(name) + " of point " + std::to_string(i) + " is not finite");
    c.lo = std::min(c.lo, values[i]);
    c.hi = std::max(c.hi, values[i]);
  }
  const double levels = std::ldexp(1.0, bits) - 1.0;
  c.step = (static_cast<double>(c.hi) - c.lo) / levels;
  return c;
}

std::uint32_t level_of(float v, const Channel& c, std::uint32_t max_level) {
  if (c.step == 0) return 0;
  const double level = std::round((static_cast<double>(v) - c.lo) / c.step);
  return static_cast<std::uint32_t>(std::clamp(level, 0.0, static_cast<double>(max_level)));
}

float value_of(std::uint32_t level, const Channel& c) {
  // The top level is the maximum itself, so the range's ends come back exactly.
  return c.step == 0 ? c.lo : static_cast<float>(c.lo + level * c.step);
}

void put_channel(ByteWriter& w, const Channel& c) {
  w.put(c.lo);
  w.put(c.hi);
}

Channel get_channel(ByteReader& r, int bits) {
  Channel c;
  c.lo = r.get<float>();
  c.hi = r.get<float>();
  if (!std::isfinite(c.lo) || !std::isfinite(c.hi) || c.hi < c.lo) r.fail("a channel range is invalid");
  c.step = (static_cast<double>(c.hi) - c.lo) / (std::ldexp(1.0, bits) - 1.0);
  return c;
}

struct Header {
  std::uint8_t flags = 0;
  std::uint64_t points = 0;
  double quantum = 0;
  double origin[3] = {0, 0, 0};
  std::array<int, 3> bits{0, 0, 0};
  int intensity_bits = 8;
  Channel intensity, time;
};

// The version byte, after the magic (left consumed).
std::uint8_t read_version(ByteReader& r) {
  if (r.get<std::uint8_t>() != kMagic0 || r.get<std::uint8_t>() != kMagic1) r.fail("not a cloud blob (bad magic)");
  const auto v = r.get<std::uint8_t>();
  if (v != kVersion && v != kExactVersion) r.fail("cloud codec version " + std::to_string(v) + " is not known to this build");
  return v;
}

// An exact blob after its version byte: flags, count, then float32 x y z per point, intensities, times.
struct ExactHeader {
  std::uint8_t flags = 0;
  std::uint64_t points = 0;
};
ExactHeader read_exact_header(ByteReader& r) {
  ExactHeader h;
  h.flags = r.get<std::uint8_t>();
  if (h.flags & ~(kHasIntensity | kHasTime)) r.fail("unknown flags");
  h.points = r.get_varint();
  const std::uint64_t per_point = 12 + ((h.flags & kHasIntensity) ? 4 : 0) + ((h.flags & kHasTime) ? 4 : 0);
  if (h.points > r.remaining() / per_point || h.points * per_point != r.remaining())
    r.fail("it claims " + std::to_string(h.points) + " points in " + std::to_string(r.remaining()) + " bytes");
  return h;
}

PointCloud decode_exact(ByteReader& r) {
  const ExactHeader h = read_exact_header(r);
  const std::size_t n = h.points;
  PointCloud cloud;
  cloud.points.resize(n);
  for (auto& p : cloud.points)
    for (int a = 0; a < 3; ++a) p[a] = r.get<float>();
  if (h.flags & kHasIntensity) {
    cloud.intensity.resize(n);
    for (auto& v : cloud.intensity) v = r.get<float>();
  }
  if (h.flags & kHasTime) {
    cloud.time.resize(n);
    for (auto& v : cloud.time) v = r.get<float>();
  }
  return cloud;
}

Header read_header(ByteReader& r) {
  Header h;
  h.flags = r.get<std::uint8_t>();
  if (h.flags & ~(kHasIntensity | kHasTime)) r.fail("unknown flags");
  h.points = r.get_varint();
  // Every point takes at least one byte of gaps: a count beyond the blob is damage, not a huge cloud.
  if (h.points > r.remaining()) r.fail("it claims " + std::to_string(h.points) + " points");
  if (h.points == 0) return h;
  h.quantum = r.get<double>();
  for (double& o : h.origin) o = r.get<double>();
  for (int& b : h.bits) b = r.get<std::uint8_t>();
  if (!(h.quantum > 0) || !std::isfinite(h.quantum) || !std::isfinite(h.origin[0]) || !std::isfinite(h.origin[1]) ||
      !std::isfinite(h.origin[2]))
    r.fail("invalid quantum or origin");
  if (h.bits[0] > 31 || h.bits[1] > 31 || h.bits[2] > 31 || h.bits[0] + h.bits[1] + h.bits[2] > 63)
    r.fail("invalid bit widths");
  if (h.flags & kHasIntensity) {
    h.intensity_bits = r.get<std::uint8_t>();
    if (h.intensity_bits != 8 && h.intensity_bits != 16) r.fail("invalid intensity width");
    h.intensity = get_channel(r, h.intensity_bits);
  }
  if (h.flags & kHasTime) h.time = get_channel(r, 16);
  return h;
}

}  // namespace

std::vector<std::uint8_t> encode_cloud(const PointCloud& cloud, const CloudCodecOptions& options) {
  if (!(options.quantum > 0) || !std::isfinite(options.quantum)) invalid("the quantum must be positive");
  if (options.intensity_bits != 8 && options.intensity_bits != 16) invalid("intensity_bits must be 8 or 16");
  const std::size_t n = cloud.size();
  if (cloud.has_intensity() && cloud.intensity.size() != n) invalid("intensity and points differ in size");
  if (cloud.has_time() && cloud.time.size() != n) invalid("time and points differ in size");
  if (n > std::numeric_limits<std::uint32_t>::max()) invalid("more than 2^32 points");

  ByteWriter w;
  w.reserve(32 + n * 7);
  w.put(kMagic0);
  w.put(kMagic1);
  w.put(kVersion);
  const std::uint8_t flags = (cloud.has_intensity() ? kHasIntensity : 0) | (cloud.has_time() ? kHasTime : 0);
  w.put(flags);
  w.put_varint(n);
  if (n == 0) return w.take();

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    if (!p.allFinite()) invalid("point " + std::to_string(i) + " is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // The grid: the finest power-of-two multiple of the asked quantum whose codes fit 63 bits.
  double quantum = options.quantum;
  std::array<int, 3> bits{};
  for (;;) {
    for (int a = 0; a < 3; ++a) bits[a] = bit_width(static_cast<std::uint64_t>(std::llround((hi[a] - lo[a]) / quantum)));
    if (bits[0] <= 31 && bits[1] <= 31 && bits[2] <= 31 && bits[0] + bits[1] + bits[2] <= 63) break;
    quantum *= 2;
  }
  const MortonCode morton(bits);

  std::vector<KeyIndex> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t q[3];
    for (int a = 0; a < 3; ++a)
      q[a] = static_cast<std::uint32_t>(std::llround((static_cast<double>(cloud.points[i][a]) - lo[a]) / quantum));
    order[i] = {morton.encode(q[0], q[1], q[2]), static_cast<std::uint32_t>(i)};
  }
  radix_sort(order, std::max(1, morton.total_bits()));  // stable: duplicates keep their input order

  w.put(quantum);
  for (int a = 0; a < 3; ++a) w.put(lo[a]);
  for (int a = 0; a < 3; ++a) w.put(static_cast<std::uint8_t>(bits[a]));
  Channel intensity, time;
  if (cloud.has_intensity()) {
    w.put(static_cast<std::uint8_t>(options.intensity_bits));
    intensity = make_channel(cloud.intensity, options.intensity_bits, "intensity");
    put_channel(w, intensity);
  }
  if (cloud.has_time()) {
    time = make_channel(cloud.time, 16, "time");
    put_channel(w, time);
  }
  std::uint64_t previous = 0;
  for (const KeyIndex& k : order) {
    w.put_varint(k.key - previous);
    previous = k.key;
  }
  if (cloud.has_intensity()) {
    const std::uint32_t max_level = (1u << options.intensity_bits) - 1;
    for (const KeyIndex& k : order) {
      const std::uint32_t level = level_of(cloud.intensity[k.index], intensity, max_level);
      if (options.intensity_bits == 8) w.put(static_cast<std::uint8_t>(level));
      else w.put(static_cast<std::uint16_t>(level));
    }
  }
  if (cloud.has_time())
    for (const KeyIndex& k : order) w.put(static_cast<std::uint16_t>(level_of(cloud.time[k.index], time, 0xFFFF)));
  return w.take();
}

std::vector<std::uint8_t> encode_cloud_exact(const PointCloud& cloud) {
  const std::size_t n = cloud.size();
  if (cloud.has_intensity() && cloud.intensity.size() != n) invalid("intensity and points differ in size");
  if (cloud.has_time() && cloud.time.size() != n) invalid("time and points differ in size");
  for (std::size_t i = 0; i < n; ++i)
    if (!cloud.points[i].allFinite()) invalid("point " + std::to_string(i) + " is not finite");
  ByteWriter w;
  w.reserve(16 + n * (12 + 4 * cloud.has_intensity() + 4 * cloud.has_time()));
  w.put(kMagic0);
  w.put(kMagic1);
  w.put(kExactVersion);
  w.put(static_cast<std::uint8_t>((cloud.has_intensity() ? kHasIntensity : 0) | (cloud.has_time() ? kHasTime : 0)));
  w.put_varint(n);
  for (const auto& p : cloud.points)
    for (int a = 0; a < 3; ++a) w.put(p[a]);
  for (const float v : cloud.intensity) w.put(v);
  for (const float v : cloud.time) w.put(v);
  return w.take();
}

PointCloud decode_cloud(std::span<const std::uint8_t> blob, const char* what) {
  ByteReader r(blob, what);
  if (read_version(r) == kExactVersion) return decode_exact(r);
  const Header h = read_header(r);
  PointCloud cloud;
  if (h.points == 0) {
    if (r.remaining() != 0) r.fail("bytes after the end");
    return cloud;
  }
  const std::size_t n = h.points;
  const MortonCode morton(h.bits);
  cloud.points.resize(n);
  std::uint64_t code = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t gap = r.get_varint();
    if (gap > (std::numeric_limits<std::uint64_t>::max() >> 1) - code) r.fail("a code gap overflows");
    code += gap;
    if (morton.total_bits() < 64 && (code >> morton.total_bits()) != 0) r.fail("a code beyond the bit widths");
    const auto q = morton.decode(code);
    for (int a = 0; a < 3; ++a) cloud.points[i][a] = static_cast<float>(h.origin[a] + q[a] * h.quantum);
  }
  if (h.flags & kHasIntensity) {
    cloud.intensity.resize(n);
    const std::size_t width = h.intensity_bits / 8;
    const auto bytes = r.get_bytes(n * width);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t level = bytes[i * width];
      if (width == 2) level |= std::uint32_t{bytes[i * 2 + 1]} << 8;
      cloud.intensity[i] = value_of(level, h.intensity);
    }
  }
  if (h.flags & kHasTime) {
    cloud.time.resize(n);
    const auto bytes = r.get_bytes(n * 2);
    for (std::size_t i = 0; i < n; ++i)
      cloud.time[i] = value_of(bytes[i * 2] | (std::uint32_t{bytes[i * 2 + 1]} << 8), h.time);
  }
  if (r.remaining() != 0) r.fail("bytes after the end");
  return cloud;
}

CloudBlobInfo cloud_blob_info(std::span<const std::uint8_t> blob, const char* what) {
  ByteReader r(blob, what);
  if (read_version(r) == kExactVersion) {
    const ExactHeader h = read_exact_header(r);
    return {static_cast<std::size_t>(h.points), 0.0, (h.flags & kHasIntensity) != 0, (h.flags & kHasTime) != 0};
  }
  const Header h = read_header(r);
  return {static_cast<std::size_t>(h.points), h.quantum, (h.flags & kHasIntensity) != 0, (h.flags & kHasTime) != 0};
}

}  // namespace artslam::storage
