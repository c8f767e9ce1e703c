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
};

/// The HTTP server (cpp-httplib) in front of a Service: /api/... goes to the service, other
/// GET paths to the static files. Every response is JSON except files and exports.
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
