#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <atomic>
#include <cstdlib>
#include <optional>
#include <unistd.h>

#include <gtest/gtest.h>

#include "core/temp_dir.hpp"
#include "core/types/keyframe.hpp"
#include "storage/map_store.hpp"
#include "storage/open_map_store.hpp"
#include "storage/postgres.hpp"
#include "storage/records.hpp"
#include "storage/sqlite.hpp"

namespace artslam::test {

// `n` points uniformly in a box of half-size `extent` around `centre`, intensity in [0, 1), seeded.
inline PointCloudPtr random_cloud(std::size_t n, std::uint64_t seed, double extent = 50.0,
                                  const Eigen::Vector3f& centre = Eigen::Vector3f::Zero(), bool intensity = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f), i01(0.f, 1.f);
  auto cloud = std::make_shared<PointCloud>();
  for (std::size_t i = 0; i < n; ++i) {
    cloud->points.push_back(centre + static_cast<float>(extent) * Eigen::Vector3f(u(rng), u(rng), 0.2f * u(rng)));
    if (intensity) cloud->intensity.push_back(i01(rng));
  }
  return cloud;
}

inline Eigen::Isometry3d pose_xyz_yaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// A keyframe at `pose` (odometry = optimised) holding `cloud`.
inline storage::KeyframeRecord keyframe_record(std::uint64_t id, const Eigen::Isometry3d& pose, PointCloudConstPtr cloud) {
  auto kf = std::make_shared<Keyframe>();
  kf->id = id;
  kf->scan_seq = 10 * id;
  kf->stamp = 0.1 * static_cast<double>(10 * id);
  kf->accum_distance = 5.0 * static_cast<double>(id);
  kf->odom = pose;
  kf->cloud = std::move(cloud);
  storage::KeyframeRecord r;
  r.keyframe = kf;
  r.optimized = pose;
  return r;
}

inline std::vector<char> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline storage::SessionSpec session_named(std::string name) {
  storage::SessionSpec spec;
  spec.name = std::move(name);
  return spec;
}

struct Failure {
  bool thrown = false;
  storage::StoreErrc code = storage::StoreErrc::kSqlite;
  std::string message;
};

// What StoreError `f` throws, if any.
inline Failure failure_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const storage::StoreError& e) {
    return {true, e.code(), e.what()};
  }
  return {};
}

// The engines the storage suite runs on: one suite, both backends (issue 16).
enum class Engine { kSqlite, kPostgres };

inline std::string engine_name(const ::testing::TestParamInfo<Engine>& info) {
  return info.param == Engine::kSqlite ? "Sqlite" : "Postgres";
}

// The test PostgreSQL server's URL: the test command starts one (tools/postgres/test_server.sh, a CTest
// fixture) and names it in ARTSLAM_TEST_POSTGRES. A test on PostgreSQL without it fails: it does not skip.
inline std::string test_postgres_url() {
  const char* url = std::getenv("ARTSLAM_TEST_POSTGRES");
  if (!url || !*url)
    throw std::runtime_error("ARTSLAM_TEST_POSTGRES is not set: run the tests with ctest (it starts the test server)");
  return url;
}

// A fresh, empty store location of an engine: a file in a temporary folder, or a schema of its own in the test
// server's database (dropped at the end), so tests running at once never meet.
class StoreLocation {
 public:
  explicit StoreLocation(Engine engine, const std::string& file = "store.db") : engine_(engine) {
    if (engine == Engine::kSqlite) {
      location_ = (dir_ / file).string();
      return;
    }
    static std::atomic<int> counter{0};
    schema_ = "t" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const std::string base = test_postgres_url();
    storage::PgConnection admin(base);
    admin.exec_script("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE; CREATE SCHEMA " + schema_);  // our names
    location_ = base + (base.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" + schema_ +
                "%2Cpublic";
  }
  ~StoreLocation() {
    if (engine_ != Engine::kPostgres) return;
    try {
      storage::PgConnection admin(test_postgres_url());
      admin.exec_script("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE");
    } catch (...) {
      // the server is gone: the test command removes it whole
    }
  }
  StoreLocation(const StoreLocation&) = delete;
  StoreLocation& operator=(const StoreLocation&) = delete;

  Engine engine() const { return engine_; }
  const std::string& location() const { return location_; }
  const TempDir& dir() const { return dir_; }
  std::unique_ptr<storage::MapStore> open(storage::StoreOptions options = {}) const {
    return storage::open_map_store(location_, options);
  }
  // A connection of its own to the store's database, going behind the store's API (as another tool would).
  std::unique_ptr<storage::SqlConnection> raw_connection() const {
    if (engine_ == Engine::kSqlite)
      return std::make_unique<storage::Database>(location_, storage::OpenMode::kExisting);
    return std::make_unique<storage::PgConnection>(location_);
  }
  // The first column of a fixed query's first row, read behind the store's API.
  std::int64_t query_int(const std::string& sql) const {
    auto db = raw_connection();
    auto q = db->cached(sql);
    return q->step() ? q->column_int(0) : 0;
  }

 private:
  Engine engine_;
  TempDir dir_;
  std::string schema_, location_;
};

// A store on a fresh location of the engine.
struct EngineStore {
  explicit EngineStore(Engine engine, storage::StoreOptions options = {})
      : location(engine), owned(location.open(options)), store(*owned) {}
  StoreLocation location;
  std::unique_ptr<storage::MapStore> owned;
  storage::MapStore& store;
};

}  // namespace artslam::test

// A storage test suite run on every engine: TEST_P(Suite, Name) bodies read the engine from GetParam().
#define ARTSLAM_STORE_SUITE(Suite)                                                               \
  class Suite : public ::testing::TestWithParam<::artslam::test::Engine> {};                     \
  INSTANTIATE_TEST_SUITE_P(Engines, Suite,                                                       \
                           ::testing::Values(::artslam::test::Engine::kSqlite,                   \
                                             ::artslam::test::Engine::kPostgres),                \
                           ::artslam::test::engine_name)
