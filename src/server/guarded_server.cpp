#include "guarded_server.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

namespace coactive::detail {
namespace {

using Clock = std::chrono::steady_clock;

std::string address_text(const sockaddr_storage& address, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  port = 0;
  if (address.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &a->sin_addr, text, sizeof(text));
    port = ntohs(a->sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&address);
    inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof(text));
    port = ntohs(a->sin6_port);
  }
  return text;
}

std::string peer_of(int socket, int& port) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  if (getpeername(socket, reinterpret_cast<sockaddr*>(&address), &length) != 0) return "?";
  return address_text(address, port);
}

/// A JSON error answered straight on a socket, before any request is read.
void refuse(int socket, int status, const char* reason, const std::string& message) {
  const std::string body = nlohmann::json{{"error", {{"status", status}, {"message", message}}}}.dump() + "\n";
  const std::string response = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                               "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                               std::to_string(body.size()) + "\r\n\r\n" + body;
  (void)::send(socket, response.data(), response.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  ::shutdown(socket, SHUT_RDWR);
  ::close(socket);
}

/// The library's socket stream, with a deadline: reads and writes wait for the socket at most
/// their timeout, and never past the phase's deadline, after which they fail and the library
/// ends the connection.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int socket, const ConnectionLimits& limits) : socket_(socket), limits_(limits) {}

  void set_deadline(std::optional<Clock::time_point> deadline) { deadline_ = deadline; }
  /// A read or write ran into the deadline: the connection ends after this request.
  bool expired() const { return expired_; }
  void clear_expired() { expired_ = false; }
  bool buffered() const { return begin_ < end_; }

  bool is_readable() const override { return buffered() || wait(POLLIN, limits_.read_timeout); }
  bool is_writable() const override { return wait(POLLOUT, limits_.write_timeout); }

  ssize_t read(char* ptr, size_t size) override {
    if (!buffered()) {
      if (!wait(POLLIN, limits_.read_timeout)) return -1;
      ssize_t n;
      do n = ::recv(socket_, buffer_, sizeof(buffer_), 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t count = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_ + begin_, count);
    begin_ += count;
    return static_cast<ssize_t>(count);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!wait(POLLOUT, limits_.write_timeout)) return -1;
    ssize_t n;
    do n = ::send(socket_, ptr, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = peer_of(socket_, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    if (getsockname(socket_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      ip.clear();
      port = 0;
      return;
    }
    ip = address_text(address, port);
  }
  socket_t socket() const override { return socket_; }

 private:
  /// Waits for `events` at most `timeout` s and never past the deadline.
  bool wait(short events, double timeout) const {
    auto limit = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    const bool by_deadline = deadline_ && *deadline_ <= limit;  // the deadline, not the timeout, ends the wait
    if (by_deadline) limit = *deadline_;
    while (true) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(limit - Clock::now()).count();
      if (left > 0) {
        pollfd p{socket_, events, 0};
        const int r = ::poll(&p, 1, static_cast<int>(left));
        if (r > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) return false;
      }
      if (by_deadline) expired_ = true;
      return false;
    }
  }

  int socket_;
  ConnectionLimits limits_;
  std::optional<Clock::time_point> deadline_;
  mutable bool expired_ = false;
  char buffer_[4096];
  std::size_t begin_ = 0, end_ = 0;
};

thread_local DeadlineStream* current_stream = nullptr;
thread_local const ConnectionLimits* current_limits = nullptr;

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

bool GuardedServer::request_expired() {
  return current_stream && current_stream->expired();
}

void GuardedServer::handling() {
  if (current_stream) current_stream->set_deadline(std::nullopt);
}

void GuardedServer::answering() {
  if (current_stream) current_stream->set_deadline(after(current_limits->answer_deadline));
}

std::size_t GuardedServer::open_connections() const {
  std::lock_guard lock(mutex_);
  return open_;
}

bool GuardedServer::process_and_close_socket(socket_t socket) {
  int port = 0;
  const std::string client = peer_of(socket, port);
  {
    std::lock_guard lock(mutex_);
    if (open_ >= limits_.max_connections) {
      refuse(socket, 503, "Service Unavailable",
             "the server has " + std::to_string(limits_.max_connections) + " connections open; try again shortly");
      return false;
    }
    if (!in_any(limits_.uncapped, client) && per_client_[client] >= limits_.max_connections_per_client) {
      refuse(socket, 429, "Too Many Requests",
             "this client has " + std::to_string(limits_.max_connections_per_client) +
                 " connections open; reuse one or close some");
      return false;
    }
    ++open_;
    ++per_client_[client];
  }
  DeadlineStream stream(socket, limits_);
  current_stream = &stream;
  current_limits = &limits_;
  // The library's keep-alive loop: up to keep_alive_max_count_ requests, each awaited at most
  // keep_alive_timeout_sec_, while the server runs; each request delivered within the deadline.
  bool served = false;
  for (std::size_t count = keep_alive_max_count_; svr_sock_ != INVALID_SOCKET && count > 0; --count) {
    // The wait for the next request, in slices so that a stopping server is noticed at once.
    const auto idle_until = after(static_cast<double>(keep_alive_timeout_sec_));
    bool readable = false;
    while (!readable && svr_sock_ != INVALID_SOCKET && Clock::now() < idle_until) {
      stream.set_deadline(std::min(idle_until, after(0.1)));
      readable = stream.is_readable();
    }
    if (!readable) break;
    stream.clear_expired();  // the idle wait's slices ran into their own deadlines
    stream.set_deadline(after(limits_.request_deadline));
    bool closed = false;
    served = process_request(stream, count == 1, closed, nullptr);
    if (!served || closed || stream.expired()) break;
  }
  current_stream = nullptr;
  current_limits = nullptr;
  ::shutdown(socket, SHUT_RDWR);
  ::close(socket);
  std::lock_guard lock(mutex_);
  --open_;
  if (--per_client_[client] == 0) per_client_.erase(client);
  return served;
}

}  // namespace coactive::detail
