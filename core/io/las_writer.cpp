#include "core/io/las_writer.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/io/io_error.hpp"

namespace artslam {

namespace {

constexpr std::uint16_t kHeaderSize = 375;  // LAS 1.4
constexpr std::uint16_t kVlrHeaderSize = 54;
constexpr std::uint8_t kFormat = 6;
constexpr std::uint16_t kRecordLength = 30;
constexpr std::uint16_t kWktRecordId = 2112;  // OGC coordinate system WKT
constexpr std::uint16_t kGlobalEncodingWkt = 1u << 4;

// Little-endian fields into a byte buffer: LAS is little-endian, as the hosts this builds for (asserted below).
class Bytes {
 public:
  template <class T>
  Bytes& put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    std::array<unsigned char, sizeof(T)> raw;
    std::memcpy(raw.data(), &v, sizeof(T));
    data_.insert(data_.end(), raw.begin(), raw.end());
    return *this;
  }
  Bytes& text(const std::string& s, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i) data_.push_back(i < s.size() ? static_cast<unsigned char>(s[i]) : 0);
    return *this;
  }
  Bytes& zeros(std::size_t n) {
    data_.insert(data_.end(), n, 0);
    return *this;
  }
  const std::vector<unsigned char>& data() const { return data_; }

 private:
  std::vector<unsigned char> data_;
};
static_assert(std::endian::native == std::endian::little, "the LAS writer assumes a little-endian host");

}  // namespace

LasWriter::LasWriter(const std::filesystem::path& file, const LasOptions& options) : file_(file), options_(options) {
  if (!(options_.scale > 0) || !options_.offset.allFinite())
    throw IoError(file_, "LAS scale must be positive and the offset finite");
  out_.open(file_, std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError(file_, "cannot create the LAS file");
  point_offset_ = kHeaderSize + (options_.wkt.empty() ? 0 : kVlrHeaderSize + static_cast<std::uint32_t>(options_.wkt.size() + 1));
  write_header();  // placeholders for counts and extents, rewritten by close()
  if (!options_.wkt.empty()) {
    Bytes vlr;
    vlr.put<std::uint16_t>(0).text("LASF_Projection", 16).put<std::uint16_t>(kWktRecordId);
    vlr.put<std::uint16_t>(static_cast<std::uint16_t>(options_.wkt.size() + 1)).text("OGC coordinate system WKT", 32);
    vlr.text(options_.wkt, options_.wkt.size() + 1);  // null-terminated
    out_.write(reinterpret_cast<const char*>(vlr.data().data()), static_cast<std::streamsize>(vlr.data().size()));
  }
  if (!out_) throw IoError(file_, "cannot write the LAS header");
}

LasWriter::~LasWriter() {
  if (closed_) return;
  try {
    close();
  } catch (...) {
  }
}

void LasWriter::write_header() {
  Bytes h;
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  const bool any = count_ > 0;
  h.text("LASF", 4).put<std::uint16_t>(options_.file_source_id);
  h.put<std::uint16_t>(options_.wkt.empty() ? 0 : kGlobalEncodingWkt);
  h.zeros(16);  // project GUID
  h.put<std::uint8_t>(1).put<std::uint8_t>(4);
  h.text("artslam map export", 32).text(options_.software, 32);
  h.put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_yday + 1)).put<std::uint16_t>(static_cast<std::uint16_t>(utc.tm_year + 1900));
  h.put<std::uint16_t>(kHeaderSize).put<std::uint32_t>(point_offset_).put<std::uint32_t>(options_.wkt.empty() ? 0 : 1);
  h.put<std::uint8_t>(kFormat).put<std::uint16_t>(kRecordLength);
  h.put<std::uint32_t>(0).zeros(20);  // legacy counts: 0 for formats 6 and above
  for (int a = 0; a < 3; ++a) h.put<double>(options_.scale);
  for (int a = 0; a < 3; ++a) h.put<double>(options_.offset[a]);
  for (int a = 0; a < 3; ++a) h.put<double>(any ? max_[a] : 0.0).put<double>(any ? min_[a] : 0.0);
  h.put<std::uint64_t>(0).put<std::uint64_t>(0).put<std::uint32_t>(0);  // no waveform data, no EVLR
  h.put<std::uint64_t>(count_);
  h.put<std::uint64_t>(count_).zeros(14 * 8);  // every point is its pulse's first (and only) return
  out_.write(reinterpret_cast<const char*>(h.data().data()), static_cast<std::streamsize>(h.data().size()));
}

namespace {
template <class T>
unsigned char* put(unsigned char* at, T v) {
  std::memcpy(at, &v, sizeof(T));
  return at + sizeof(T);
}
constexpr std::size_t kFlushBytes = std::size_t{1} << 20;
}  // namespace

void LasWriter::add(const LasPoint& p) {
  std::array<unsigned char, kRecordLength> record;
  unsigned char* r = record.data();
  for (int a = 0; a < 3; ++a) {
    const double units = std::round((p.position[a] - options_.offset[a]) / options_.scale);
    if (!std::isfinite(units) || units < std::numeric_limits<std::int32_t>::min() ||
        units > std::numeric_limits<std::int32_t>::max())
      throw IoError(file_, "point " + std::to_string(count_) + ": a coordinate does not fit LAS's 32-bit integers at scale " +
                               std::to_string(options_.scale) + " around the offset (choose an offset nearer the data)");
    r = put<std::int32_t>(r, static_cast<std::int32_t>(units));
    const double stored = units * options_.scale + options_.offset[a];
    max_rounding_ = std::max(max_rounding_, std::abs(stored - p.position[a]));
    min_[a] = std::min(min_[a], stored);
    max_[a] = std::max(max_[a], stored);
  }
  r = put<std::uint16_t>(r, static_cast<std::uint16_t>(std::lround(std::clamp(p.intensity, 0.f, 1.f) * 65535.f)));
  r = put<std::uint8_t>(r, 0x11);  // return 1 of 1
  r = put<std::uint8_t>(r, 0);     // classification flags, scanner channel, scan direction, edge of flight line
  r = put<std::uint8_t>(r, p.classification);
  r = put<std::uint8_t>(r, p.user_data);
  r = put<std::int16_t>(r, 0);  // scan angle
  r = put<std::uint16_t>(r, p.point_source_id);
  put<double>(r, p.gps_time);
  buffer_.insert(buffer_.end(), record.begin(), record.end());
  if (buffer_.size() >= kFlushBytes) flush();
  ++count_;
}

void LasWriter::flush() {
  out_.write(reinterpret_cast<const char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
}

void LasWriter::close() {
  if (closed_) return;
  closed_ = true;
  flush();
  out_.seekp(0);
  write_header();
  out_.close();
  if (!out_) throw IoError(file_, "cannot finish the LAS file (disk full?)");
}

}  // namespace artslam
