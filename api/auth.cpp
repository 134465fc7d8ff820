#include "api/auth.hpp"

#include <cctype>
#include <cstdio>

#include "api/errors.hpp"

namespace artslam::api {

namespace {

// Compares without an early exit, so the time taken does not reveal how much of a token matched.
bool same_token(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i % (b.empty() ? 1 : b.size())]);
  return diff == 0 && !b.empty();
}

bool listed(const std::vector<std::string>& list, const std::string& token) {
  bool found = false;
  for (const auto& t : list) found |= same_token(token, t);
  return found;
}

}  // namespace

void authorize(const Tokens& tokens, const std::string& header, Access needed) {
  if (needed == Access::kOpen || tokens.empty()) return;
  if (header.empty()) throw unauthorized("this call needs an 'Authorization: Bearer <token>' header");
  // The scheme is case-insensitive (RFC 9110 §11.1); the token is not.
  const std::size_t space = header.find(' ');
  std::string scheme = header.substr(0, space);
  for (auto& c : scheme) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::size_t start = space == std::string::npos ? header.size() : header.find_first_not_of(' ', space);
  if (scheme != "bearer" || start == std::string::npos || start >= header.size())
    throw unauthorized("the Authorization header must be 'Bearer <token>'");
  const std::string token = header.substr(start);
  if (listed(tokens.read_write, token)) return;
  if (listed(tokens.read_only, token)) {
    if (needed == Access::kWrite) throw forbidden("this token is read-only; the call changes data");
    return;
  }
  throw unauthorized("unknown token");
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  // 127.0.0.0/8 as four decimal octets.
  int octets[4] = {-1, -1, -1, -1};
  char tail = 0;
  if (std::sscanf(host.c_str(), "%d.%d.%d.%d%c", &octets[0], &octets[1], &octets[2], &octets[3], &tail) != 4)
    return false;
  for (int o : octets)
    if (o < 0 || o > 255) return false;
  return octets[0] == 127;
}

}  // namespace artslam::api
