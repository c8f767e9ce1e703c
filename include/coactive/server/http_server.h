#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "coactive/server/service.h"

namespace coactive {

/// Options of the HTTP front end (docs/api.md, *Limits* and *Security*).
struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   ///< 0: any free port (see HttpServer::bind)
  std::filesystem::path web_dir;     ///< static files served at "/"; empty: a built-in page
  std::size_t max_body_bytes = kMaxRequestBytes;
  /// Connections served at once, one worker thread each; a connection beyond them is answered
  /// 503 and closed.
  std::size_t max_connections = 64;
  /// Connections one client address may hold at once; beyond them it is answered 429.
  std::size_t max_connections_per_client = 16;
  /// s a connection may take to deliver a whole request (from its opening, or from the end of
  /// the previous response on a kept-alive connection); then it is closed. Bounds slow clients.
  double request_deadline = 15.0;
  int listen_backlog = 1024;  ///< pending connections the kernel queues
  /// /api requests one client address may make per second on average, and at once (a token
  /// bucket); beyond them 429 with Retry-After.
  double requests_per_second = 100.0;
  double request_burst = 200.0;
  /// Host names (as in the Host header, without the port) the server answers besides its own
  /// address; a loopback server always answers localhost, 127.0.0.1 and [::1]. A server bound
  /// to every address (0.0.0.0, ::) answers any name unless this list is given.
  std::vector<std::string> allowed_hosts;
  /// Addresses or ranges ("10.0.0.0/8", "::1") of reverse proxies (load balancers) in front of
  /// this server. For a request whose connection comes from one, the client the per-client
  /// request rate counts is the one its X-Forwarded-For header names (the rightmost entry
  /// that is no trusted proxy), and the host the Host and Origin rules check is its
  /// X-Forwarded-Host when it has one; a trusted proxy's connections are not capped per
  /// client (they are many clients'). These headers are ignored from any other address.
  std::vector<std::string> trusted_proxies;
  /// When not empty, every /api request must present it, as the header
  /// "Authorization: Bearer TOKEN" or the query parameter token=TOKEN (401 otherwise); the
  /// static files stay public. See valid_access_token for what a token may hold.
  std::string access_token;
};

/// An empty string when `token` can be an access token (at least 8 characters, each a letter,
/// digit or one of - . _ ~, so that it goes into a URL unescaped), else what is wrong with it.
std::string access_token_problem(const std::string& token);

/// An empty string when `text` is an IP address or a range of them (ADDRESS/PREFIX), as
/// HttpServerOptions::trusted_proxies takes, else what is wrong with it.
std::string trusted_proxy_problem(const std::string& text);

/// True for the names of this machine's loopback interface: localhost, 127.x.y.z, ::1, [::1].
bool is_loopback_host(const std::string& host);

/// The HTTP server (cpp-httplib) in front of a Service: /api/... goes to the service, other
/// GET paths to the static files. Every response is JSON except files and exports. Before any
/// route: a Host header must name this server (403 otherwise: DNS rebinding), a write (POST,
/// PUT, PATCH, DELETE) with an Origin header must come from this server's own origin (403:
/// cross-site requests), and a write with a body must say Content-Type: application/json (415).
/// @throws std::invalid_argument when options.access_token is not a valid token, or an entry of
///   options.trusted_proxies is not an address or a range
class HttpServer {
 public:
  HttpServer(Service& service, HttpServerOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds the socket; returns the bound port.
  /// @throws std::runtime_error when the address cannot be bound
  int bind();
  /// Serves until stop() is called (from another thread or a signal watcher).
  /// @pre bind() succeeded
  void listen();
  void stop();
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coactive
