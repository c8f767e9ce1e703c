#pragma once

// cpp-httplib's server with the bounds a server on a network needs: connections at once and
// per client address, and deadlines for delivering a request and writing an answer, enforced
// by the socket stream that serves each connection (docs/api.md, *Limits*). Used by
// http_server.cpp only.

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "client_address.h"

namespace coactive::detail {

struct ConnectionLimits {
  std::size_t max_connections = 64;
  std::size_t max_connections_per_client = 16;
  double request_deadline = 15.0;  ///< s to deliver a request, from its first byte
  double answer_deadline = 60.0;   ///< s to write an answer to the client
  double read_timeout = 5.0;       ///< s without a byte while a request is read
  double write_timeout = 5.0;      ///< s without progress while an answer is written
  std::vector<AddressRange> uncapped;  ///< addresses not capped per client (trusted proxies)
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits) : limits_(limits) {}

  /// The phase of the connection the calling worker serves: its handler runs (no deadline),
  /// or its answer is being written (the answer deadline). No-op off a connection's worker.
  static void handling();
  static void answering();
  /// The calling worker's request was not delivered within the request deadline (the library
  /// then answers 400; the error handler says 408).
  static bool request_expired();

  /// Connections open now (for tests and diagnostics).
  std::size_t open_connections() const;

 private:
  /// Serves one accepted connection on a worker: refuses it beyond the limits, else reads and
  /// answers its requests (kept alive as the library would) through a deadline stream.
  bool process_and_close_socket(socket_t socket) override;

  ConnectionLimits limits_;
  mutable std::mutex mutex_;
  std::size_t open_ = 0;
  std::map<std::string, std::size_t> per_client_;
};

}  // namespace coactive::detail
