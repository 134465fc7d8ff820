#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace artslam::api {

// Request counters and latency histograms per route (the route's template, not its path, so the number of
// series stays small), in Prometheus text format for /metrics. Thread safe.
class HttpMetrics {
 public:
  void record(const std::string& route, const std::string& method, int status, double seconds);
  std::string prometheus() const;

  static constexpr std::array<double, 9> kBuckets{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 2.5};

 private:
  struct Latency {
    std::array<std::uint64_t, kBuckets.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;  // route, method, status
  std::map<std::pair<std::string, std::string>, Latency> latency_;               // route, method
};

}  // namespace artslam::api
