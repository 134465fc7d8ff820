#include "api/http_metrics.hpp"

#include <sstream>

namespace artslam::api {

void HttpMetrics::record(const std::string& route, const std::string& method, int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, method, status}];
  auto& l = latency_[{route, method}];
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) ++l.buckets[i];
  ++l.count;
  l.sum += seconds;
}

std::string HttpMetrics::prometheus() const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "# HELP artslam_http_requests_total HTTP requests answered, by route template, method and status.\n"
         "# TYPE artslam_http_requests_total counter\n";
  for (const auto& [key, n] : requests_)
    out << "artslam_http_requests_total{route=\"" << std::get<0>(key) << "\",method=\"" << std::get<1>(key)
        << "\",code=\"" << std::get<2>(key) << "\"} " << n << '\n';
  out << "# HELP artslam_http_request_duration_seconds Time in the handler (after the body was read).\n"
         "# TYPE artslam_http_request_duration_seconds histogram\n";
  for (const auto& [key, l] : latency_) {
    const std::string labels = "route=\"" + key.first + "\",method=\"" + key.second + "\"";
    for (std::size_t i = 0; i < kBuckets.size(); ++i)
      out << "artslam_http_request_duration_seconds_bucket{" << labels << ",le=\"" << kBuckets[i] << "\"} "
          << l.buckets[i] << '\n';
    out << "artslam_http_request_duration_seconds_bucket{" << labels << ",le=\"+Inf\"} " << l.count << '\n';
    out << "artslam_http_request_duration_seconds_sum{" << labels << "} " << l.sum << '\n';
    out << "artslam_http_request_duration_seconds_count{" << labels << "} " << l.count << '\n';
  }
  return out.str();
}

}  // namespace artslam::api
