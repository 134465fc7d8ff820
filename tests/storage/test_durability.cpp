#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "core/temp_dir.hpp"
#include "crash_data.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/sqlite_map_store.hpp"

extern char** environ;

using artslam::storage::MapStore;
using artslam::storage::SqliteMapStore;

namespace {

struct Acked {
  std::set<std::uint64_t> scans, keyframes;
};

// Runs the crash writer on `store` for `ms` milliseconds, SIGKILLs it, and returns what it acknowledged.
Acked run_and_kill(const std::string& store, int ms) {
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  posix_spawn_file_actions_addclose(&actions, out[1]);
  const char* writer = ARTSLAM_CRASH_WRITER;
  char* argv[] = {const_cast<char*>(writer), const_cast<char*>(store.c_str()), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, writer, &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  if (spawned != 0) throw std::runtime_error(std::string("cannot start ") + writer);

  std::string text;
  char buffer[4096];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  bool killed = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (!killed && left.count() <= 0) {
      kill(pid, SIGKILL);
      killed = true;
    }
    pollfd p{out[0], POLLIN, 0};
    poll(&p, 1, killed ? 1000 : static_cast<int>(std::max<long>(1, left.count())));
    if (p.revents & (POLLIN | POLLHUP)) {
      const ssize_t n = read(out[0], buffer, sizeof buffer);
      if (n <= 0) break;  // EOF: the writer is gone
      text.append(buffer, static_cast<std::size_t>(n));
    }
  }
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL))
    throw std::runtime_error("the crash writer ended by itself (status " + std::to_string(status) + ")");

  Acked acked;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (lines.eof()) break;  // a line cut by the kill has no newline: not an acknowledgement
    std::istringstream fields(line);
    std::string kind;
    std::uint64_t id = 0;
    fields >> kind >> id;
    (kind == "scan" ? acked.scans : acked.keyframes).insert(id);
  }
  return acked;
}

}  // namespace

// Issue 6: an acknowledged write survives SIGKILL at any moment. 30 rounds on one file, each continuing
// where the last was killed; after each, every scan and keyframe ever acknowledged is there and intact,
// and the database passes PRAGMA integrity_check.
TEST(Durability, AcknowledgedWritesSurviveSigkill) {
  artslam::test::TempDir dir;
  const std::string path = (dir / "crash.db").string();
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> delay_ms(40, 300);
  Acked all;
  // As stored: scans bit for bit, keyframe clouds quantised.
  std::map<std::uint64_t, artslam::PointCloud> expected_scans, expected_keyframes;
  auto as_stored = [](const artslam::PointCloud& c) {
    return artslam::storage::decode_cloud(artslam::storage::encode_cloud(c));
  };
  // At least 30 rounds, and on until enough writes were acknowledged for the test to mean much (a slow build,
  // ASan on a busy machine, acknowledges fewer per round); bounded.
  const auto enough = [&] { return all.scans.size() > 60 && all.keyframes.size() > 20; };
  for (int round = 0; round < 30 || (!enough() && round < 300); ++round) {
    const Acked acked = run_and_kill(path, round == 0 ? 400 : delay_ms(rng));
    all.scans.insert(acked.scans.begin(), acked.scans.end());
    all.keyframes.insert(acked.keyframes.begin(), acked.keyframes.end());

    SqliteMapStore store(path);
    ASSERT_EQ(store.integrity_check(), "ok") << "round " << round;
    const auto map = store.find_map("crash");
    ASSERT_TRUE(map);
    const auto session = store.find_session(map->id, "drive");
    ASSERT_TRUE(session);
    for (std::uint64_t seq : all.scans) {
      const auto scan = store.get_scan(session->id, seq);
      ASSERT_TRUE(scan) << "acknowledged scan " << seq << " lost in round " << round;
      if (!expected_scans.count(seq)) expected_scans[seq] = *artslam::test::crash::scan_cloud(seq);
      const auto& expected = expected_scans[seq];
      ASSERT_EQ(scan->cloud->points, expected.points) << "scan " << seq;
      ASSERT_EQ(scan->cloud->intensity, expected.intensity) << "scan " << seq;
    }
    for (std::uint64_t id : all.keyframes) {
      const auto kf = store.get_keyframe(session->id, id);
      ASSERT_TRUE(kf) << "acknowledged keyframe " << id << " lost in round " << round;
      if (!expected_keyframes.count(id)) expected_keyframes[id] = as_stored(*artslam::test::crash::keyframe_cloud(id));
      const auto& expected = expected_keyframes[id];
      ASSERT_EQ(kf->keyframe->cloud->points, expected.points) << "keyframe " << id;
      ASSERT_EQ(kf->keyframe->odom.matrix(), artslam::test::crash::keyframe_pose(id).matrix());
    }
    // Keyframes, their frames, edges and front-end state were written together.
    const auto info = store.get_session(session->id);
    EXPECT_EQ(info.frames, info.keyframes);
    EXPECT_EQ(info.edges, info.keyframes > 0 ? info.keyframes - 1 : 0);
    if (info.keyframes > 0) {
      EXPECT_EQ(store.load_frontend_state(session->id)->bytes.front(), static_cast<std::uint8_t>(info.keyframes - 1));
    }
  }
  std::printf("acknowledged before the kills: %zu scans, %zu keyframes\n", all.scans.size(), all.keyframes.size());
  EXPECT_GT(all.scans.size(), 60u) << "too few writes acknowledged for the test to mean much";
  EXPECT_GT(all.keyframes.size(), 20u);
}
