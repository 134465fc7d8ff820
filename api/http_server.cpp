#include "api/http_server.hpp"

#include <arpa/inet.h>
#include <malloc.h>
#include <microhttpd.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "api/router.hpp"
#include "api/validation.hpp"

namespace artslam::api {

namespace {

// A refused request's body is read and dropped up to this size, so its connection stays good for the next
// request; a larger one is not waited for: the answer goes at once and the connection is closed after it.
constexpr std::uint64_t kDrainBeforeClosing = 1u << 20;

// glibc keeps freed memory for reuse; after a large answer the process gives it back, so RSS falls again
// (issue 14, item 8) instead of staying at its peak.
constexpr std::size_t kLargeAnswer = 8u << 20;
void give_back_memory() { malloc_trim(0); }

// Runs the handlers: MHD's polling thread only moves bytes, never waits for a handler.
class HandlerPool {
 public:
  explicit HandlerPool(int threads) {
    for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { run(); });
  }
  ~HandlerPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    ready_.notify_all();
    for (auto& t : threads_) t.join();
  }
  void post(std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    ready_.notify_one();
  }

 private:
  void run() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
};

// One request on its way through MHD's calls of the access handler.
struct Call {
  httplib::Request req;
  httplib::Response res;
  std::size_t limit = 0;
  bool refused = false;  // res holds the answer; the body is dropped
  bool handled = false;
};

// A content provider's output (httplib's DataSink) cut to MHD's buffers.
struct Streamed {
  httplib::ContentProvider provider;
  httplib::ContentProviderResourceReleaser releaser;
  std::size_t length = 0;
  bool chunked = false;
  std::size_t offset = 0;
  std::string pending;
  bool finished = false;
};

ssize_t read_streamed(void* cls, std::uint64_t, char* buf, std::size_t max) {
  auto& s = *static_cast<Streamed*>(cls);
  while (s.pending.empty() && !s.finished) {
    if (!s.chunked && s.offset >= s.length) {
      s.finished = true;
      break;
    }
    httplib::DataSink sink;
    sink.write = [&s](const char* d, std::size_t n) {
      s.pending.append(d, n);
      s.offset += n;
      return true;
    };
    sink.done = [&s] { s.finished = true; };
    sink.is_writable = [] { return true; };
    if (!s.provider(s.offset, s.chunked ? 0 : s.length - s.offset, sink)) return MHD_CONTENT_READER_END_WITH_ERROR;
  }
  if (s.pending.empty()) return MHD_CONTENT_READER_END_OF_STREAM;
  const std::size_t n = std::min(max, s.pending.size());
  std::memcpy(buf, s.pending.data(), n);
  s.pending.erase(0, n);
  return static_cast<ssize_t>(n);
}

MHD_Result queue(MHD_Connection* connection, httplib::Response& res) {
  MHD_Response* r = nullptr;
  if (res.content_provider_) {
    auto* s = new Streamed{res.content_provider_, res.content_provider_resource_releaser_, res.content_length_,
                           res.is_chunked_content_provider_, 0, {}, false};
    r = MHD_create_response_from_callback(s->chunked ? MHD_SIZE_UNKNOWN : s->length, 64 * 1024, &read_streamed, s,
                                          [](void* p) {
                                            auto* streamed = static_cast<Streamed*>(p);
                                            const auto releaser = std::move(streamed->releaser);
                                            delete streamed;  // the provider and what it holds (a cloud, a lease)
                                            if (releaser) releaser(true);
                                            give_back_memory();
                                          });
  } else {
    auto* body = new std::string(std::move(res.body));  // handed over, not copied
    r = MHD_create_response_from_buffer_with_free_callback_cls(
        body->size(), body->data(),
        [](void* p) {
          const bool large = static_cast<std::string*>(p)->size() > kLargeAnswer;
          delete static_cast<std::string*>(p);
          if (large) give_back_memory();
        },
        body);
  }
  if (!r) return MHD_NO;
  for (const auto& [key, value] : res.headers)
    if (key != "Content-Length" && key != "Transfer-Encoding") MHD_add_response_header(r, key.c_str(), value.c_str());
  const MHD_Result ok = MHD_queue_response(connection, static_cast<unsigned>(res.status > 0 ? res.status : 200), r);
  MHD_destroy_response(r);
  return ok;
}

MHD_Result add_header(void* cls, MHD_ValueKind, const char* key, std::size_t key_size, const char* value,
                      std::size_t value_size) {
  static_cast<httplib::Request*>(cls)->headers.emplace(std::string(key, key_size),
                                                        value ? std::string(value, value_size) : std::string());
  return MHD_YES;
}

MHD_Result add_param(void* cls, MHD_ValueKind, const char* key, std::size_t key_size, const char* value,
                     std::size_t value_size) {
  static_cast<httplib::Request*>(cls)->params.emplace(std::string(key, key_size),
                                                       value ? std::string(value, value_size) : std::string());
  return MHD_YES;
}

bool large_or_unknown_body(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  try {
    const auto length = declared_length(req);
    return length && *length > kDrainBeforeClosing;
  } catch (const ApiError&) {
    return true;  // a length that cannot be trusted frames nothing
  }
}

sockaddr_storage resolve(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found)
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(port) + " (not an address of this machine)");
  sockaddr_storage addr{};
  std::memcpy(&addr, found->ai_addr, found->ai_addrlen);
  freeaddrinfo(found);
  return addr;
}

}  // namespace

void check_listen_address(const std::string& host) { resolve(host, 0); }

struct HttpServer::Impl {
  explicit Impl(std::shared_ptr<const RouteTable> t, int threads, int head_timeout_s)
      : table(std::move(t)), pool(threads), head_timeout(std::chrono::seconds(head_timeout_s)) {}

  // The head deadline (libmicrohttpd has none: a head dripping a byte a second is never idle). Each open
  // connection is known with the moment it began waiting for a head; a sweep shuts the socket of one past
  // its deadline, and libmicrohttpd then closes it as a peer that hung up. Entries go in the CLOSED
  // notification, under the same lock, and libmicrohttpd closes the socket only after that notification:
  // a socket number is never shut after it was closed (and perhaps reused).
  struct Waiting {
    MHD_socket fd = MHD_INVALID_SOCKET;
    bool in_head = true;
    std::chrono::steady_clock::time_point since;
  };
  void head_begins(MHD_Connection* c) {
    std::lock_guard lock(heads_mutex);
    if (const auto it = heads.find(c); it != heads.end()) it->second.in_head = true, it->second.since = Clock::now();
  }
  void head_done(MHD_Connection* c) {
    std::lock_guard lock(heads_mutex);
    if (const auto it = heads.find(c); it != heads.end()) it->second.in_head = false;
  }
  static void on_connection(void* cls, MHD_Connection* c, void**, MHD_ConnectionNotificationCode code) {
    auto& self = *static_cast<Impl*>(cls);
    std::lock_guard lock(self.heads_mutex);
    if (code == MHD_CONNECTION_NOTIFY_CLOSED) {
      self.heads.erase(c);
      return;
    }
    const MHD_ConnectionInfo* info = MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_FD);
    if (info) self.heads[c] = Waiting{info->connect_fd, true, Clock::now()};
  }
  void sweep_heads() {
    std::unique_lock lock(heads_mutex);
    while (!sweeper_stop) {
      heads_wake.wait_for(lock, std::chrono::seconds(1));
      const auto now = Clock::now();
      for (auto& [c, w] : heads)
        if (w.in_head && w.fd != MHD_INVALID_SOCKET && now - w.since > head_timeout) {
          ::shutdown(w.fd, SHUT_RDWR);
          w.fd = MHD_INVALID_SOCKET;  // once
        }
    }
  }
  using Clock = std::chrono::steady_clock;

  static MHD_Result on_request(void* cls, MHD_Connection* connection, const char* url, const char* method,
                               const char*, const char* upload, std::size_t* upload_size, void** con_cls) {
    auto& self = *static_cast<Impl*>(cls);
    auto* call = static_cast<Call*>(*con_cls);
    if (!call) {
      self.head_done(connection);
      call = new Call;
      *con_cls = call;
      call->req.method = method;
      call->req.path = url;
      MHD_get_connection_values_n(connection, MHD_HEADER_KIND, &add_header, &call->req);
      MHD_get_connection_values_n(connection, MHD_GET_ARGUMENT_KIND, &add_param, &call->req);
      if (self.table->refuse(call->req, call->res)) {
        call->refused = true;
        return large_or_unknown_body(call->req) ? queue(connection, call->res) : MHD_YES;
      }
      call->limit = self.table->body_limit(call->req);
      return MHD_YES;
    }
    if (*upload_size > 0) {
      if (!call->refused) {
        if (call->req.body.size() + *upload_size > call->limit) {
          call->refused = true;
          std::string().swap(call->req.body);
          reply_error(call->res, payload_too_large("request bodies of " + call->req.method + " " + printable(call->req.path) +
                                                   " may hold at most " + std::to_string(call->limit) + " bytes"));
        } else {
          call->req.body.append(upload, *upload_size);
        }
      }
      *upload_size = 0;
      return MHD_YES;
    }
    if (call->refused || call->handled) return queue(connection, call->res);
    call->handled = true;
    {
      std::lock_guard lock(self.mutex);
      ++self.in_flight;
    }
    MHD_suspend_connection(connection);
    self.pool.post([&self, connection, call] {
      try {
        self.table->dispatch(call->req, call->res);
      } catch (const std::exception&) {
        reply_error(call->res, internal_error("the request failed"));
      }
      MHD_resume_connection(connection);
      // Notified under the lock: stop() may return, and the server be destroyed, as soon as in_flight is 0,
      // so nothing here may touch `self` after the lock is let go (TSan saw the condition variable destroyed
      // under a notify_all).
      std::lock_guard lock(self.mutex);
      --self.in_flight;
      self.idle.notify_all();
    });
    return MHD_YES;
  }

  static void on_completed(void* cls, MHD_Connection* connection, void** con_cls, MHD_RequestTerminationCode) {
    delete static_cast<Call*>(*con_cls);
    *con_cls = nullptr;
    static_cast<Impl*>(cls)->head_begins(connection);  // kept alive: the next head's clock starts
  }

  std::shared_ptr<const RouteTable> table;
  HandlerPool pool;
  MHD_Daemon* daemon = nullptr;
  MHD_socket listen_fd = MHD_INVALID_SOCKET;
  int port = 0;
  std::mutex mutex;
  std::condition_variable idle;
  int in_flight = 0;
  bool stopped = false, clean = true;

  std::chrono::steady_clock::duration head_timeout;
  std::mutex heads_mutex;
  std::condition_variable heads_wake;
  std::unordered_map<MHD_Connection*, Waiting> heads;
  bool sweeper_stop = false;
  std::thread sweeper;
};

HttpServer::HttpServer(const HttpServerOptions& o, std::shared_ptr<const RouteTable> table)
    : impl_(std::make_unique<Impl>(std::move(table), o.handler_threads, o.head_timeout_s)) {
  sockaddr_storage addr = resolve(o.host, o.port);
  unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_ALLOW_SUSPEND_RESUME;
  if (addr.ss_family == AF_INET6) flags |= MHD_USE_IPv6;
  impl_->daemon = MHD_start_daemon(
      flags, static_cast<std::uint16_t>(o.port), nullptr, nullptr, &Impl::on_request, impl_.get(),
      MHD_OPTION_SOCK_ADDR, reinterpret_cast<sockaddr*>(&addr), MHD_OPTION_CONNECTION_TIMEOUT,
      static_cast<unsigned>(o.idle_timeout_s), MHD_OPTION_CONNECTION_LIMIT, static_cast<unsigned>(o.max_connections),
      MHD_OPTION_PER_IP_CONNECTION_LIMIT, static_cast<unsigned>(o.max_connections_per_client),
      MHD_OPTION_NOTIFY_COMPLETED, &Impl::on_completed, impl_.get(), MHD_OPTION_NOTIFY_CONNECTION,
      &Impl::on_connection, impl_.get(), MHD_OPTION_END);
  if (!impl_->daemon)
    throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) +
                             " (address in use, or not an address of this machine)");
  impl_->port = MHD_get_daemon_info(impl_->daemon, MHD_DAEMON_INFO_BIND_PORT)->port;
  impl_->sweeper = std::thread([s = impl_.get()] { s->sweep_heads(); });
}

HttpServer::~HttpServer() {
  // A handler still running owns a suspended connection: leave the daemon to the process's exit then.
  if (!stop(60)) static_cast<void>(impl_.release());
}

int HttpServer::port() const { return impl_->port; }

bool HttpServer::stop(int timeout_s) {
  auto& s = *impl_;
  {
    std::unique_lock lock(s.mutex);
    if (s.stopped) return s.clean;
    s.stopped = true;
    if (s.daemon) s.listen_fd = MHD_quiesce_daemon(s.daemon);
    s.clean = s.idle.wait_for(lock, std::chrono::seconds(timeout_s), [&] { return s.in_flight == 0; });
  }
  {
    std::lock_guard lock(s.heads_mutex);
    s.sweeper_stop = true;
  }
  s.heads_wake.notify_all();
  if (s.sweeper.joinable()) s.sweeper.join();
  // A connection still suspended in a handler must not be freed under it: then the process's exit ends it.
  if (!s.clean) return false;
  MHD_stop_daemon(s.daemon);
  if (s.listen_fd != MHD_INVALID_SOCKET) ::close(s.listen_fd);
  s.daemon = nullptr;
  return true;
}

}  // namespace artslam::api
