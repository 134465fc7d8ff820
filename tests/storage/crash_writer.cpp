// A helper program for the durability test (test_durability.cpp): writes scans and keyframes into the
// store at argv[1] for ever, continuing where the store ends, and prints "scan N" / "keyframe K" on stdout
// (flushed) only after the write that stored it returned. The test SIGKILLs it at random moments.
#include <cstdio>
#include <exception>

#include "crash_data.hpp"
#include "storage/sqlite_map_store.hpp"

using namespace artslam;
using namespace artslam::storage;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s STORE\n", argv[0]);
    return 2;
  }
  try {
    SqliteMapStore store(argv[1]);
    const auto map = store.find_map("crash") ? *store.find_map("crash") : store.create_map("crash");
    const auto found = store.find_session(map.id, "drive");
    const SessionInfo session = found ? *found : store.create_session(map.id, test::session_named("drive"));
    std::uint64_t seq = session.scans_received, keyframe = session.keyframes;
    for (;; ++seq) {
      store.put_scan(session.id, Scan{seq, 0.1 * static_cast<double>(seq), test::crash::scan_cloud(seq)});
      std::printf("scan %llu\n", static_cast<unsigned long long>(seq));
      std::fflush(stdout);
      if (seq % test::crash::kKeyframeEvery == 2) {
        ResultBatch batch;
        batch.keyframes.push_back(test::keyframe_record(keyframe, test::crash::keyframe_pose(keyframe),
                                                        test::crash::keyframe_cloud(keyframe)));
        if (keyframe > 0)
          batch.edges.push_back(relative_edge(EdgeType::kOdometry, keyframe - 1, keyframe,
                                              test::crash::keyframe_pose(keyframe - 1).inverse() *
                                                  test::crash::keyframe_pose(keyframe),
                                              Matrix6d::Identity()));
        FramePose frame;
        frame.seq = seq;
        frame.keyframe = true;
        frame.keyframe_id = keyframe;
        frame.pose = test::crash::keyframe_pose(keyframe);
        batch.frames.push_back(frame);
        batch.frontend = FrontEndState{seq, std::vector<std::uint8_t>(64, static_cast<std::uint8_t>(keyframe))};
        store.put_results(session.id, batch);
        std::printf("keyframe %llu\n", static_cast<unsigned long long>(keyframe));
        std::fflush(stdout);
        ++keyframe;
      }
      if (seq % test::crash::kOptimizeEvery == 9) {
        std::vector<KeyframePose> poses;
        for (std::uint64_t k = 0; k < keyframe; ++k)
          poses.push_back({k, test::crash::keyframe_pose(k) * test::pose_xyz_yaw(0.001 * static_cast<double>(seq), 0, 0, 0)});
        store.update_optimized_poses(session.id, poses);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crash writer: %s\n", e.what());
    return 1;
  }
}
