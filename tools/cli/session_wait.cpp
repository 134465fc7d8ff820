#include "tools/cli/session_wait.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "api/json_codec.hpp"

namespace artslam::cli {

api::SessionStatus wait_for_session(api::ApiClient& client, const std::string& map, const std::string& session,
                                    double poll_s) {
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  for (;;) {
    const auto s = client.get_session(map, session);
    if (tty) {
      std::fprintf(stderr, "\r%s: %s, %llu/%llu scans processed, %llu keyframes, %llu loops, %.1f scans/s   ",
                   s.name.c_str(), s.state.c_str(), static_cast<unsigned long long>(s.scans_processed),
                   static_cast<unsigned long long>(s.scans_received), static_cast<unsigned long long>(s.keyframes),
                   static_cast<unsigned long long>(s.loops), s.scans_per_s);
      std::fflush(stderr);
    }
    if (s.state == "done" || s.state == "failed") {
      if (tty) std::fprintf(stderr, "\n");
      return s;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

void print_session(const api::SessionStatus& s, bool json) {
  if (json) {
    std::cout << api::to_json(s).dump(2) << '\n';
    return;
  }
  std::cout << "session " << s.id << " '" << s.name << "' of map '" << s.map << "': " << s.state << '\n'
            << "  scans received " << s.scans_received;
  if (s.expected_scans) std::cout << " of " << *s.expected_scans;
  std::cout << ", processed " << s.scans_processed << ", keyframes " << s.keyframes << ", loops " << s.loops
            << ", GPS fixes " << s.gps_fixes << ", IMU samples " << s.imu_samples << '\n';
  if (s.cross_session_loops > 0) std::cout << "  loops to earlier sessions of the map " << s.cross_session_loops << '\n';
  if (s.placement) {
    const auto& p = *s.placement;
    std::cout << "  in the map frame by " << p.method;
    if (p.method == "lidar" && p.keyframe_id && p.map_session_id && p.map_keyframe_id)
      std::cout << ": keyframe " << *p.keyframe_id << " matched keyframe " << *p.map_keyframe_id << " of session "
                << *p.map_session_id << " (fitness " << p.fitness.value_or(0) << " m², overlap "
                << p.overlap.value_or(0) << ", after " << p.searches.value_or(0) << " searches), confirmed by keyframe "
                << p.confirmed_keyframe_id.value_or(0);
    std::cout << '\n';
  } else if (s.state == "done") {
    std::cout << "  not placed in the map frame (its own frame)\n";
  }
  if (s.scans_per_s > 0) std::cout << "  processing " << s.scans_per_s << " scans/s\n";
  if (!s.error.empty()) std::cout << "  error: " << s.error << '\n';
}

}  // namespace artslam::cli
