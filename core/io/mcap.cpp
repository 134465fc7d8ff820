#include "core/io/mcap.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>

#include "core/io/io_error.hpp"

namespace artslam {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kChunkIndex = 0x08, kStatistics = 0x0B, kDataEnd = 0x0F,
};
constexpr std::uint64_t kRecordHead = 9;           // opcode, length
constexpr std::uint64_t kMaxChunk = 1ull << 30;    // a chunk's uncompressed size this reader takes
constexpr std::uint64_t kMaxRecord = 1ull << 31;   // an unchunked record's size

// Little-endian fields of one record's content, bounds-checked.
class Fields {
 public:
  Fields(std::span<const std::uint8_t> bytes, const fs::path& file, std::uint64_t at) : b_(bytes), file_(file), at_(at) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(b_[p_ + i]) << (8 * i));
    p_ += sizeof(T);
    return v;
  }
  std::string string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(b_.data() + p_), n);
    p_ += n;
    return s;
  }
  std::span<const std::uint8_t> bytes32(const char* what) { return take(get<std::uint32_t>(what), what); }
  std::span<const std::uint8_t> bytes64(const char* what) { return take(get<std::uint64_t>(what), what); }
  std::span<const std::uint8_t> rest() { return b_.subspan(p_); }

 private:
  std::span<const std::uint8_t> take(std::uint64_t n, const char* what) {
    need(n, what);
    const auto s = b_.subspan(p_, n);
    p_ += n;
    return s;
  }
  void need(std::uint64_t n, const char* what) const {
    if (b_.size() - p_ < n)
      throw IoError(file_, std::string("record at byte ") + std::to_string(at_) + ": ends inside its " + what);
  }
  std::span<const std::uint8_t> b_;
  const fs::path& file_;
  std::uint64_t at_;
  std::size_t p_ = 0;
};

struct Chunk {
  std::uint64_t offset = 0;  // of its record in the file
  std::uint64_t length = 0;  // of the record, head included
};

// One record as found: opcode, where its content starts, how long it is.
struct RecordHead {
  std::uint8_t op = 0;
  std::uint64_t offset = 0, length = 0;
};

class McapBag : public BagReader {
 public:
  explicit McapBag(fs::path file) : file_(std::move(file)) {
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw IoError(file_, "cannot open");
    size_ = fs::file_size(file_);
    std::array<std::uint8_t, 8> magic{};
    if (!in.read(reinterpret_cast<char*>(magic.data()), 8) || magic != kMagic)
      throw IoError(file_, "not an MCAP file (no MCAP magic at its start)");
    if (!read_summary(in)) linear_structure(in);
  }

  const fs::path& file() const override { return file_; }
  const std::vector<BagTopic>& topics() const override { return topics_; }
  std::vector<std::string> warnings() const override {
    std::lock_guard lock(mutex_);
    return warnings_;
  }

  void scan(const std::function<bool(std::uint32_t)>&,
            const std::function<void(const BagMessageRef&, std::span<const std::uint8_t>)>& visit) const override {
    std::ifstream in(file_, std::ios::binary);
    std::vector<std::uint8_t> content, records;
    std::uint64_t seen = 0;
    for (const auto& unit : units_) {
      const RecordHead h = head_at(in, unit.offset);
      read_content(in, h, content);
      if (h.op == kMessage) {
        visit_message(content, unit.offset, unit.offset, visit), ++seen;
        continue;
      }
      uncompress(content, unit.offset, records);
      for_each_record(records, unit.offset, [&](std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t at) {
        if (op == kMessage) visit_message(body, unit.offset, at, visit), ++seen;
      });
    }
    if (expected_messages_ && seen != *expected_messages_) {
      std::lock_guard lock(mutex_);
      warnings_.push_back(file_.string() + ": the summary counts " + std::to_string(*expected_messages_) +
                          " messages, its chunks hold " + std::to_string(seen) + " (messages outside chunks are not read)");
    }
  }

  std::vector<std::uint8_t> read(const BagMessageRef& ref) const override {
    std::lock_guard lock(mutex_);
    std::ifstream in(file_, std::ios::binary);
    const RecordHead h = head_at(in, ref.where);
    if (h.op == kMessage) {
      std::vector<std::uint8_t> content;
      read_content(in, h, content);
      return {content.begin() + static_cast<std::ptrdiff_t>(content.size() - ref.size), content.end()};
    }
    if (cached_at_ != ref.where) {
      std::vector<std::uint8_t> content;
      read_content(in, h, content);
      cached_at_ = std::nullopt;
      uncompress(content, ref.where, cached_);
      cached_at_ = ref.where;
    }
    if (ref.offset > cached_.size() || cached_.size() - ref.offset < ref.size)
      throw IoError(file_, "chunk at byte " + std::to_string(ref.where) + " changed since the bag was opened");
    return {cached_.begin() + static_cast<std::ptrdiff_t>(ref.offset),
            cached_.begin() + static_cast<std::ptrdiff_t>(ref.offset + ref.size)};
  }

 private:
  RecordHead head_at(std::ifstream& in, std::uint64_t offset) const {
    std::array<std::uint8_t, kRecordHead> b{};
    in.clear();
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(reinterpret_cast<char*>(b.data()), b.size()))
      throw IoError(file_, "cannot read the record at byte " + std::to_string(offset));
    RecordHead h;
    h.op = b[0];
    for (int i = 0; i < 8; ++i) h.length |= std::uint64_t{b[1 + i]} << (8 * i);
    h.offset = offset + kRecordHead;
    return h;
  }

  void read_content(std::ifstream& in, const RecordHead& h, std::vector<std::uint8_t>& out) const {
    if (h.length > size_ - std::min(size_, h.offset) || h.length > kMaxRecord)
      throw IoError(file_, "record at byte " + std::to_string(h.offset - kRecordHead) + " runs past the end of the file");
    out.resize(h.length);
    in.seekg(static_cast<std::streamoff>(h.offset));
    if (!in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(h.length)))
      throw IoError(file_, "cannot read the record at byte " + std::to_string(h.offset - kRecordHead));
  }

  // The records inside a chunk (or a summary section): opcode, content, and its offset in `bytes`.
  template <class F>
  void for_each_record(std::span<const std::uint8_t> bytes, std::uint64_t at, F&& f) const {
    std::size_t p = 0;
    while (p < bytes.size()) {
      if (bytes.size() - p < kRecordHead)
        throw IoError(file_, "chunk at byte " + std::to_string(at) + ": a record head cut short at its byte " + std::to_string(p));
      std::uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= std::uint64_t{bytes[p + 1 + i]} << (8 * i);
      if (len > bytes.size() - p - kRecordHead)
        throw IoError(file_, "chunk at byte " + std::to_string(at) + ": the record at its byte " + std::to_string(p) + " runs past its end");
      f(bytes[p], bytes.subspan(p + kRecordHead, len), p + kRecordHead);
      p += kRecordHead + len;
    }
  }

  void visit_message(std::span<const std::uint8_t> body, std::uint64_t where, std::uint64_t at,
                     const std::function<void(const BagMessageRef&, std::span<const std::uint8_t>)>& visit) const {
    Fields f(body, file_, where);
    const auto channel = f.get<std::uint16_t>("channel_id");
    f.get<std::uint32_t>("sequence");
    const auto log_time = f.get<std::uint64_t>("log_time");
    f.get<std::uint64_t>("publish_time");
    const auto it = channel_topic_.find(channel);
    if (it == channel_topic_.end())
      throw IoError(file_, "message in the record at byte " + std::to_string(where) + " is on channel " + std::to_string(channel) +
                               ", which no channel record declares");
    const auto data = f.rest();
    BagMessageRef ref;
    ref.topic = it->second;
    ref.log_time = static_cast<std::int64_t>(log_time);
    ref.where = where;
    ref.offset = at + 22;  // channel, sequence, two times
    ref.size = data.size();
    visit(ref, data);
  }

  // A chunk record's content to its records, uncompressed and checked.
  void uncompress(std::span<const std::uint8_t> content, std::uint64_t at, std::vector<std::uint8_t>& out) const {
    Fields f(content, file_, at);
    f.get<std::uint64_t>("message_start_time");
    f.get<std::uint64_t>("message_end_time");
    const auto size = f.get<std::uint64_t>("uncompressed_size");
    const auto crc = f.get<std::uint32_t>("uncompressed_crc");
    const std::string compression = f.string("compression");
    const auto records = f.bytes64("records");
    const auto where = "chunk at byte " + std::to_string(at) + ": ";
    if (size > kMaxChunk)
      throw IoError(file_, where + "claims " + std::to_string(size) + " bytes uncompressed, more than the 1 GiB this reader takes");
    // What the compressed bytes can hold at most, checked before the allocation (a damaged size field).
    if (compression.empty() && records.size() != size)
      throw IoError(file_, where + "uncompressed, yet its size differs from its records'");
    if (compression == "zstd") {
      const auto declared = ZSTD_getFrameContentSize(records.data(), records.size());
      if (declared == ZSTD_CONTENTSIZE_ERROR) throw IoError(file_, where + "its records are not a zstd frame");
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != size)
        throw IoError(file_, where + "its zstd frame holds " + std::to_string(declared) + " bytes, not the " + std::to_string(size) + " it claims");
    }
    if (compression == "lz4" && size > 255 * records.size() + 65536)
      throw IoError(file_, where + "claims " + std::to_string(size) + " bytes from " + std::to_string(records.size()) +
                               " lz4 bytes, more than lz4 can expand to");
    out.resize(size);
    if (compression.empty()) {
      std::copy(records.begin(), records.end(), out.begin());
    } else if (compression == "zstd") {
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), records.data(), records.size());
      if (ZSTD_isError(n)) throw IoError(file_, where + "zstd: " + ZSTD_getErrorName(n));
      if (n != size) throw IoError(file_, where + "zstd gave " + std::to_string(n) + " bytes, not " + std::to_string(size));
    } else if (compression == "lz4") {
      lz4_frames(records, out, where);
    } else {
      throw IoError(file_, where + "compression '" + compression + "' is not read (zstd, lz4 or none)");
    }
    if (crc != 0 && crc32(0, out.data(), static_cast<uInt>(out.size())) != crc)
      throw IoError(file_, where + "its records fail their CRC (the file is damaged)");
  }

  void lz4_frames(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out, const std::string& where) const {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw IoError(file_, where + "lz4: no context");
    const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, &LZ4F_freeDecompressionContext);
    std::size_t src = 0, dst = 0;
    while (src < in.size()) {
      std::size_t src_n = in.size() - src, dst_n = out.size() - dst;
      const std::size_t hint = LZ4F_decompress(ctx.get(), out.data() + dst, &dst_n, in.data() + src, &src_n, nullptr);
      if (LZ4F_isError(hint)) throw IoError(file_, where + "lz4: " + LZ4F_getErrorName(hint));
      src += src_n;
      dst += dst_n;
      if (src_n == 0 && dst_n == 0) break;  // more output than the chunk says it holds
    }
    if (dst != out.size() || src != in.size())
      throw IoError(file_, where + "lz4 gave " + std::to_string(dst) + " bytes, not " + std::to_string(out.size()));
  }

  void add_schema(std::span<const std::uint8_t> body, std::uint64_t at) {
    Fields f(body, file_, at);
    const auto id = f.get<std::uint16_t>("schema id");
    schema_name_[id] = f.string("schema name");
  }

  void add_channel(std::span<const std::uint8_t> body, std::uint64_t at) {
    Fields f(body, file_, at);
    const auto id = f.get<std::uint16_t>("channel id");
    const auto schema = f.get<std::uint16_t>("schema_id");
    BagTopic t;
    t.name = f.string("topic");
    t.encoding = f.string("message_encoding");
    const auto s = schema_name_.find(schema);
    t.type = schema == 0 ? "" : s != schema_name_.end() ? s->second : "";
    if (schema != 0 && s == schema_name_.end())
      throw IoError(file_, "channel " + std::to_string(id) + " (" + t.name + ") names schema " + std::to_string(schema) +
                               ", which no schema record declares");
    if (channel_topic_.count(id)) return;  // repeated (in chunks and the summary)
    // Channels of one topic (a recorder restarting its publisher) read as one topic.
    const auto same = std::find_if(topics_.begin(), topics_.end(), [&](const BagTopic& x) { return x.name == t.name; });
    if (same != topics_.end() && (same->type != t.type || same->encoding != t.encoding))
      throw IoError(file_, "topic " + t.name + " is recorded as both " + same->type + " and " + t.type);
    channel_topic_[id] = static_cast<std::uint32_t>(same - topics_.begin());
    if (same == topics_.end()) topics_.push_back(std::move(t));
  }

  // With a summary: schemas, channels and the chunks from it, if it indexes every message.
  bool read_summary(std::ifstream& in) {
    constexpr std::uint64_t kFooter = kRecordHead + 20;
    if (size_ < 8 + kFooter + 8) return false;
    std::array<std::uint8_t, kFooter + 8> tail{};
    in.seekg(static_cast<std::streamoff>(size_ - tail.size()));
    if (!in.read(reinterpret_cast<char*>(tail.data()), tail.size())) return false;
    if (!std::equal(kMagic.begin(), kMagic.end(), tail.end() - 8) || tail[0] != Op::kFooter) {
      warnings_.push_back(file_.string() + ": no MCAP footer (a recording cut short?): read by a linear scan");
      return false;
    }
    Fields footer(std::span<const std::uint8_t>(tail).subspan(kRecordHead, 20), file_, size_ - tail.size());
    const auto summary_start = footer.get<std::uint64_t>("summary_start");
    if (summary_start == 0) {
      warnings_.push_back(file_.string() + ": no MCAP summary: read by a linear scan");
      return false;
    }
    const std::uint64_t footer_at = size_ - tail.size();
    if (summary_start < 8 || summary_start > footer_at) throw IoError(file_, "the footer's summary_start points outside the file");
    std::vector<std::uint8_t> summary(footer_at - summary_start);
    in.seekg(static_cast<std::streamoff>(summary_start));
    if (!in.read(reinterpret_cast<char*>(summary.data()), static_cast<std::streamsize>(summary.size())))
      throw IoError(file_, "cannot read the summary section");
    std::vector<Chunk> chunks;
    std::optional<std::uint64_t> counted;
    for_each_record(summary, summary_start, [&](std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t at) {
      at += summary_start;
      if (op == kSchema) add_schema(body, at);
      else if (op == kChannel) add_channel(body, at);
      else if (op == kStatistics) counted = Fields(body, file_, at).get<std::uint64_t>("message_count");
      else if (op == kChunkIndex) {
        Fields f(body, file_, at);
        f.get<std::uint64_t>("message_start_time");
        f.get<std::uint64_t>("message_end_time");
        Chunk c;
        c.offset = f.get<std::uint64_t>("chunk_start_offset");
        c.length = f.get<std::uint64_t>("chunk_length");
        if (c.offset < 8 || c.offset >= summary_start || c.length > summary_start - c.offset)
          throw IoError(file_, "the chunk index at byte " + std::to_string(at) + " points outside the data section");
        chunks.push_back(c);
      }
    });
    // Without statistics there may be messages outside the chunks: only a linear scan finds them all.
    if (chunks.empty() || !counted) {
      warnings_.push_back(file_.string() + ": the MCAP summary indexes no chunks: read by a linear scan");
      topics_.clear(), channel_topic_.clear(), schema_name_.clear();
      return false;
    }
    std::sort(chunks.begin(), chunks.end(), [](const Chunk& a, const Chunk& b) { return a.offset < b.offset; });
    for (const auto& c : chunks) units_.push_back(c);
    expected_messages_ = counted;
    return true;
  }

  // Without a summary: every record from the start; chunks are opened for the channels they declare.
  void linear_structure(std::ifstream& in) {
    std::uint64_t at = 8;
    std::vector<std::uint8_t> content, records;
    while (at < size_) {
      if (size_ - at < kRecordHead) {
        warnings_.push_back(file_.string() + ": cut short at byte " + std::to_string(at) + ": read up to there");
        break;
      }
      const RecordHead h = head_at(in, at);
      if (h.length > size_ - h.offset) {
        warnings_.push_back(file_.string() + ": cut short in the record at byte " + std::to_string(at) + " (opcode " +
                            std::to_string(h.op) + "): read up to there");
        break;
      }
      if (h.op == kDataEnd || h.op == kFooter) break;
      if (h.op == kSchema || h.op == kChannel || h.op == kChunk) {
        read_content(in, h, content);
        if (h.op == kSchema) add_schema(content, at);
        else if (h.op == kChannel) add_channel(content, at);
        else {
          uncompress(content, at, records);
          for_each_record(records, at, [&](std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t) {
            if (op == kSchema) add_schema(body, at);
            else if (op == kChannel) add_channel(body, at);
          });
          units_.push_back({at, kRecordHead + h.length});
        }
      } else if (h.op == kMessage) {
        units_.push_back({at, kRecordHead + h.length});
      }
      at = h.offset + h.length;
    }
  }

  fs::path file_;
  std::uint64_t size_ = 0;
  std::vector<BagTopic> topics_;
  std::map<std::uint16_t, std::uint32_t> channel_topic_;
  std::map<std::uint16_t, std::string> schema_name_;
  std::vector<Chunk> units_;  // chunks and unchunked messages, in file order
  std::optional<std::uint64_t> expected_messages_;
  mutable std::vector<std::string> warnings_;
  mutable std::mutex mutex_;
  mutable std::vector<std::uint8_t> cached_;  // the chunk read last: scans are read in order
  mutable std::optional<std::uint64_t> cached_at_;
};

}  // namespace

BagReaderPtr open_mcap(const fs::path& file) { return std::make_shared<McapBag>(file); }

}  // namespace artslam
