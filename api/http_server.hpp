#pragma once
#include <memory>
#include <string>

#include "api/route_table.hpp"

// The HTTP server of the API: GNU libmicrohttpd (event-driven, epoll) moves the bytes, a pool of handler
// threads runs the routes. A socket that sends nothing holds no thread, only its connection buffer, so slow or
// idle clients cannot starve the others (issue 14); each request's head is checked (RouteTable::refuse)
// before a byte of its body is read, and its body never grows past its route's limit.

namespace artslam::api {

struct HttpServerOptions {
  std::string host = "127.0.0.1";  // an address of this machine, or a name that resolves to one
  int port = 0;                    // 0: any free port
  int handler_threads = 16;        // requests handled at once (a slow handler holds one)
  int idle_timeout_s = 30;         // a connection that sends nothing for this long is closed
  int head_timeout_s = 30;         // a request head (line + headers) must be whole this long after the
                                   // connection opened or its previous answer went out, else it is closed
  int max_connections = 2048;      // open at once; beyond, new ones are refused
  int max_connections_per_client = 512;  // from one address
};

// Throws std::runtime_error("cannot listen on HOST ...") when `host` is not an address (or a name of one).
void check_listen_address(const std::string& host);

class HttpServer {
 public:
  // Binds and starts serving `table` (throws std::runtime_error naming the address when it cannot listen).
  HttpServer(const HttpServerOptions& options, std::shared_ptr<const RouteTable> table);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;
  // Stops accepting, lets the requests being handled finish (at most `timeout_s`), closes every connection.
  // False if a handler was still running then (the server is left to the process's exit). Idempotent.
  bool stop(int timeout_s);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace artslam::api
