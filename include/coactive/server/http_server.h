#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "coactive/server/service.h"

namespace coactive {

/// Options of the HTTP front end (docs/api.md).
struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   ///< 0: any free port (see HttpServer::bind)
  std::filesystem::path web_dir;     ///< static files served at "/"; empty: a built-in page
  std::size_t max_body_bytes = kMaxRequestBytes;
  std::size_t threads = 8;           ///< request worker threads
  /// When not empty, every /api request must present it, as the header
  /// "Authorization: Bearer TOKEN" or the query parameter token=TOKEN (401 otherwise); the
  /// static files stay public. See valid_access_token for what a token may hold.
  std::string access_token;
};

/// An empty string when `token` can be an access token (at least 8 characters, each a letter,
/// digit or one of - . _ ~, so that it goes into a URL unescaped), else what is wrong with it.
std::string access_token_problem(const std::string& token);

/// The HTTP server (cpp-httplib) in front of a Service: /api/... goes to the service, other
/// GET paths to the static files. Every response is JSON except files and exports.
/// @throws std::invalid_argument when options.access_token is not a valid token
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
