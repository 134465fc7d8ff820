#pragma once
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>

// Bytes on a TCP socket to the server, for requests no HTTP client library would send (a negative or doubled
// Content-Length, a body declared and never sent, bytes that are not UTF-8 in the path).

namespace artslam::test {

struct RawAnswer {
  std::string text;      // what the server sent before it closed or the time ran out
  bool closed = false;   // the server closed the connection
  double seconds = 0;    // from the last byte sent to the whole answer, the close or the time-out
  int status() const {   // of the first response line, 0 if none
    if (text.rfind("HTTP/1.", 0) != 0 || text.size() < 12) return 0;
    return std::stoi(text.substr(9, 3));
  }
  std::string body() const {
    const auto at = text.find("\r\n\r\n");
    return at == std::string::npos ? std::string() : text.substr(at + 4);
  }
  bool has_header(const std::string& line) const { return text.find("\r\n" + line + "\r\n") != std::string::npos; }
};

class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    if (fd_ < 0) throw std::runtime_error("socket() failed");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect() failed");
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Reads one whole response (its head and Content-Length bytes), or until the server closes the connection
  // or `timeout_s` passes.
  RawAnswer receive(double timeout_s) {
    RawAnswer a;
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    char buf[65536];
    while (elapsed() < timeout_s) {
      pollfd p{fd_, POLLIN, 0};
      const int left_ms = static_cast<int>((timeout_s - elapsed()) * 1000) + 1;
      if (::poll(&p, 1, left_ms) <= 0) continue;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        a.closed = true;
        break;
      }
      a.text.append(buf, static_cast<std::size_t>(n));
      if (complete(a.text)) break;
    }
    a.seconds = elapsed();
    return a;
  }

 private:
  static bool complete(const std::string& text) {
    const auto end = text.find("\r\n\r\n");
    if (end == std::string::npos) return false;
    std::size_t length = 0;
    const auto at = text.find("\r\nContent-Length: ");
    if (at != std::string::npos && at < end) length = std::stoul(text.substr(at + 18));
    return text.size() >= end + 4 + length;
  }
  int fd_;
};

inline RawAnswer raw_request(int port, const std::string& bytes, double timeout_s = 5.0) {
  RawConnection c(port);
  c.send(bytes);
  return c.receive(timeout_s);
}

}  // namespace artslam::test
