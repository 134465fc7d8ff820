#include "storage/ros2_sqlite_bag.hpp"

#include <sqlite3.h>

#include <map>
#include <mutex>

#include "core/io/io_error.hpp"
#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kHeadBytes = 256;

class SqliteBag : public BagReader {
 public:
  explicit SqliteBag(fs::path file) : file_(std::move(file)) {
    try {
      db_ = std::make_unique<Database>(file_.string(), OpenMode::kReadOnly);
      if (db_->query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name IN ('topics', 'messages')") != 2)
        throw IoError(file_, "an SQLite file without rosbag2's topics and messages tables: not a ROS 2 bag");
      auto q = db_->prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id");
      while (q.step()) {
        topic_index_[q.column_int(0)] = static_cast<std::uint32_t>(topics_.size());
        topics_.push_back({q.column_text(1), q.column_text(2), q.column_text(3)});
      }
    } catch (const StoreError& e) {
      throw IoError(file_, std::string("not a readable SQLite bag: ") + e.what());
    }
  }

  const fs::path& file() const override { return file_; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  void scan(const std::function<bool(std::uint32_t)>& whole,
            const std::function<void(const BagMessageRef&, std::span<const std::uint8_t>)>& visit) const override {
    std::lock_guard lock(mutex_);
    try {
      // length() of a blob does not read it; a scan's payload is read as far as its header only.
      auto q = db_->prepare("SELECT id, topic_id, timestamp, length(data) FROM messages ORDER BY id");
      std::vector<std::uint8_t> bytes;
      while (q.step()) {
        BagMessageRef ref;
        ref.where = static_cast<std::uint64_t>(q.column_int(0));
        const auto topic = topic_index_.find(q.column_int(1));
        if (topic == topic_index_.end())
          throw IoError(file_, "message " + std::to_string(ref.where) + " is on topic id " + std::to_string(q.column_int(1)) +
                                   ", which the topics table does not hold");
        ref.topic = topic->second;
        ref.log_time = q.column_int(2);
        ref.size = static_cast<std::uint64_t>(q.column_int(3));
        blob(ref.where, whole(ref.topic) ? ref.size : std::min<std::uint64_t>(ref.size, kHeadBytes), bytes);
        visit(ref, bytes);
      }
    } catch (const StoreError& e) {
      throw IoError(file_, std::string("unreadable: ") + e.what());
    }
  }

  std::vector<std::uint8_t> read(const BagMessageRef& ref) const override {
    std::lock_guard lock(mutex_);
    std::vector<std::uint8_t> bytes;
    blob(ref.where, ref.size, bytes);
    return bytes;
  }

 private:
  // The first `n` bytes of message `id`'s payload.
  void blob(std::uint64_t id, std::uint64_t n, std::vector<std::uint8_t>& out) const {
    sqlite3_blob* b = nullptr;
    if (sqlite3_blob_open(db_->handle(), "main", "messages", "data", static_cast<sqlite3_int64>(id), 0, &b) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_->handle());
      sqlite3_blob_close(b);
      throw IoError(file_, "message " + std::to_string(id) + ": " + why);
    }
    const std::unique_ptr<sqlite3_blob, decltype(&sqlite3_blob_close)> guard(b, &sqlite3_blob_close);
    const auto size = static_cast<std::uint64_t>(sqlite3_blob_bytes(b));
    if (n > size) throw IoError(file_, "message " + std::to_string(id) + " changed since the bag was opened");
    out.resize(n);
    if (n > 0 && sqlite3_blob_read(b, out.data(), static_cast<int>(n), 0) != SQLITE_OK)
      throw IoError(file_, "message " + std::to_string(id) + ": " + sqlite3_errmsg(db_->handle()));
  }

  fs::path file_;
  std::unique_ptr<Database> db_;
  std::vector<BagTopic> topics_;
  std::map<std::int64_t, std::uint32_t> topic_index_;
  mutable std::mutex mutex_;
};

}  // namespace

BagReaderPtr open_ros2_sqlite(const fs::path& db3) { return std::make_shared<SqliteBag>(db3); }

BagOpeners bag_openers() {
  BagOpeners o;
  o.sqlite = open_ros2_sqlite;
  return o;
}

}  // namespace artslam::storage
