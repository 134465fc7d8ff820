#pragma once
#include <stdexcept>
#include <string>

namespace artslam::api {

// An answer that is not a success (DESIGN §7): the HTTP status, a short machine-readable code and a
// detail saying what was wrong, sent as {"error": code, "detail": detail}. Services throw it; the routes
// turn it into the response. retry_after_s > 0 adds a Retry-After header (back-pressure: 429, 503).
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string code, const std::string& detail, int retry_after_s = 0);
  int status() const { return status_; }
  const std::string& code() const { return code_; }
  std::string detail() const { return what(); }
  int retry_after_s() const { return retry_after_s_; }

 private:
  int status_;
  std::string code_;
  int retry_after_s_;
};

ApiError bad_request(const std::string& detail);              // 400 bad_request: malformed body or parameter
ApiError unauthorized(const std::string& detail);             // 401 unauthorized: no or unknown token
ApiError forbidden(const std::string& detail);                // 403 forbidden: read-only token on a write
ApiError not_found(const std::string& detail);                // 404 not_found: unknown map, session, route
ApiError method_not_allowed(const std::string& detail);       // 405 method_not_allowed (with an Allow header)
ApiError conflict(const std::string& detail);                 // 409 conflict: name taken, wrong session state
ApiError length_required(const std::string& detail);          // 411 length_required: a body without its length
ApiError payload_too_large(const std::string& detail);        // 413 payload_too_large
ApiError unsupported_media_type(const std::string& detail);   // 415 unsupported_media_type
ApiError too_many_requests(const std::string& detail, int retry_after_s);  // 429 too_many_requests
ApiError internal_error(const std::string& detail);           // 500 internal
ApiError unavailable(const std::string& detail, int retry_after_s);        // 503 unavailable

}  // namespace artslam::api
