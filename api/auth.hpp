#pragma once
#include <string>
#include <vector>

namespace artslam::api {

// Who may do what (issue 7, Safety): every /v1 call carries `Authorization: Bearer <token>`; read-only
// tokens may read, read-write tokens may also write. /healthz, /metrics and /openapi.json are open.
enum class Access { kOpen, kRead, kWrite };

struct Tokens {
  std::vector<std::string> read_only, read_write;
  bool empty() const { return read_only.empty() && read_write.empty(); }
};

// Throws ApiError: 401 when the header is missing, malformed or names an unknown token, 403 when a
// read-only token asks for a write. With no tokens configured at all, /v1 is open: the server then
// refuses to listen beyond loopback (server/main.cpp). Tokens are compared in constant time.
void authorize(const Tokens& tokens, const std::string& authorization_header, Access needed);

// Whether a listen address is loopback only (127.0.0.0/8, ::1, localhost).
bool is_loopback_host(const std::string& host);

}  // namespace artslam::api
