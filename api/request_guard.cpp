#include <cctype>
#include <memory>

#include "api/router.hpp"
#include "api/validation.hpp"

// The check of a request's head, before httplib reads its body (Router::install_guard). httplib calls the
// pre-routing handler once the request line and headers are parsed and before it reads any content, so a
// request refused here never costs its body's memory, nor waits for a body that will not come.

namespace artslam::api {

namespace {

using httplib::Server;

// Exactly one decimal Content-Length (RFC 9112 §6.3: a list, a sign or a second header is an error, and two
// that differ are how requests are smuggled past a proxy).
std::optional<std::uint64_t> declared_length(const httplib::Request& req) {
  const std::size_t count = req.get_header_value_count("Content-Length");
  if (count == 0) return std::nullopt;
  if (count > 1) throw bad_request("the request has " + std::to_string(count) + " Content-Length headers; send one");
  const std::string text = req.get_header_value("Content-Length");
  if (text.empty() || text.size() > 19)
    throw bad_request("Content-Length '" + printable(text) + "' is not a byte count");
  for (char c : text)
    if (!std::isdigit(static_cast<unsigned char>(c)))
      throw bad_request("Content-Length '" + printable(text) + "' is not a byte count");
  if (req.has_header("Transfer-Encoding"))
    throw bad_request("the request has both Content-Length and Transfer-Encoding; send one");
  return std::stoull(text);
}

bool chunked(const httplib::Request& req) {
  std::string te = req.get_header_value("Transfer-Encoding");
  for (auto& c : te) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return te.find("chunked") != std::string::npos;
}

// httplib 0.11 keeps a connection open after a pre-routing answer, and would read the unread body as the next
// request on it; it closes a connection whose content provider fails. So the answer goes out whole through a
// provider that then reports failure: the client has its answer, the body is never read, the socket closes.
void answer_and_close(httplib::Response& res) {
  auto body = std::make_shared<const std::string>(std::move(res.body));
  res.body.clear();
  res.set_content_provider(body->size(), "application/json",
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(body->data() + offset, length);
                             return false;
                           });
}

// Bodies up to this size are read before a refusal (the handler refuses them, the connection stays good);
// larger ones are refused on their headers, so no request costs more memory than this before its token and
// size are checked. (Refused early, a body the client sends anyway meets a closed socket: it may see a reset
// rather than the answer. A lingering close needs the socket, which httplib does not give a handler.)
constexpr std::uint64_t kReadBeforeRefusing = 1u << 20;

bool declares_body(const httplib::Request& req, const std::optional<std::uint64_t>& length) {
  return (length && *length > 0) || req.has_header("Transfer-Encoding");
}

}  // namespace

void Router::install_guard() {
  server_.set_pre_routing_handler([bound = bound_, &options = options_, &metrics = metrics_](
                                      const httplib::Request& req, httplib::Response& res) {
    std::string route = "(unrouted)";
    try {
      if (!is_utf8(req.path)) throw bad_request("the request path is not UTF-8");
      for (const auto& [key, value] : req.params)
        if (!is_utf8(key) || !is_utf8(value)) throw bad_request("the query string is not UTF-8");
      const auto length = declared_length(req);

      if ((req.method == "POST" || req.method == "PUT") && !length && !chunked(req))
        throw length_required(req.method + " needs a Content-Length header (0 for an empty body)");

      const std::string method = req.method == "HEAD" ? "GET" : req.method;
      const Bound* match = nullptr;
      std::string allow;
      for (const auto& b : bound) {
        if (!std::regex_match(req.path, b.regex)) continue;
        route = b.path;
        if (b.method == method) {
          match = &b;
          break;
        }
        if (allow.find(b.method) == std::string::npos) allow += (allow.empty() ? "" : ", ") + b.method;
      }
      if (!match && allow.empty()) return Server::HandlerResponse::Unhandled;  // not the API's: httplib's 404, the viewer
      if (!match) {
        if (allow.find("GET") != std::string::npos) allow += ", HEAD";
        allow += ", OPTIONS";
        if (req.method == "OPTIONS") {
          res.status = 204;
          res.set_header("Allow", allow);
          metrics.record(route, req.method, res.status, 0.0);
          return Server::HandlerResponse::Handled;
        }
        reply_error(res, method_not_allowed(req.method + " is not a method of " + route + "; it allows " + allow));
        res.set_header("Allow", allow);
        if (declares_body(req, length)) answer_and_close(res);
        metrics.record(route, req.method, res.status, 0.0);
        return Server::HandlerResponse::Handled;
      }
      const bool large = chunked(req) || (length && *length > kReadBeforeRefusing);
      if (!large) return Server::HandlerResponse::Unhandled;  // the handler checks token and size, body read
      authorize(options.tokens, req.get_header_value("Authorization"), match->access);
      if (length && *length > match->body_limit)
        throw payload_too_large(match->method + " " + match->path + " bodies may hold at most " +
                                std::to_string(match->body_limit) + " bytes; this one declares " + std::to_string(*length));
    } catch (const ApiError& e) {
      if (e.status() == 400 && options.log) options.log("warn", req.method + " " + printable(req.path) + ": " + e.what());
      reply_error(res, e);
      std::optional<std::uint64_t> length;
      try {
        length = declared_length(req);
      } catch (const ApiError&) {
        length = 1;  // malformed: close
      }
      if (declares_body(req, length)) answer_and_close(res);
      metrics.record(route, req.method, res.status, 0.0);
      return Server::HandlerResponse::Handled;
    }
    return Server::HandlerResponse::Unhandled;
  });
}

}  // namespace artslam::api
