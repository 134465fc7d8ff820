#include "api/errors.hpp"

namespace artslam::api {

ApiError::ApiError(int status, std::string code, const std::string& detail, int retry_after_s)
    : std::runtime_error(detail), status_(status), code_(std::move(code)), retry_after_s_(retry_after_s) {}

ApiError bad_request(const std::string& detail) { return {400, "bad_request", detail}; }
ApiError unauthorized(const std::string& detail) { return {401, "unauthorized", detail}; }
ApiError forbidden(const std::string& detail) { return {403, "forbidden", detail}; }
ApiError not_found(const std::string& detail) { return {404, "not_found", detail}; }
ApiError method_not_allowed(const std::string& detail) { return {405, "method_not_allowed", detail}; }
ApiError conflict(const std::string& detail) { return {409, "conflict", detail}; }
ApiError length_required(const std::string& detail) { return {411, "length_required", detail}; }
ApiError payload_too_large(const std::string& detail) { return {413, "payload_too_large", detail}; }
ApiError unsupported_media_type(const std::string& detail) { return {415, "unsupported_media_type", detail}; }
ApiError too_many_requests(const std::string& detail, int retry_after_s) {
  return {429, "too_many_requests", detail, retry_after_s};
}
ApiError internal_error(const std::string& detail) { return {500, "internal", detail}; }
ApiError unavailable(const std::string& detail, int retry_after_s) {
  return {503, "unavailable", detail, retry_after_s};
}

}  // namespace artslam::api
