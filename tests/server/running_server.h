#pragma once
// A store, a service and an HTTP server on an ephemeral loopback port, and helpers the server
// tests share. Include after the Eigen and coactive headers: it pulls in <httplib.h>, whose
// <resolv.h> defines a _res macro that breaks Eigen headers included after it.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/server/http_server.h"
#include "coactive/server/service.h"
#include "coactive/store/store.h"

#include <httplib.h>

namespace coactive {
namespace server_testing {

using nlohmann::json;

/// A store, a service and an HTTP server on an ephemeral loopback port.
class Running {
 public:
  explicit Running(const std::filesystem::path& db, const std::string& access_token = "",
                   const std::function<void(HttpServerOptions&)>& adjust = {},
                   const std::function<void(ServiceOptions&)>& adjust_service = {})
      : Running(std::make_unique<SqliteStore>(db, StoreOptions{"normal"}), access_token, adjust, adjust_service) {}
  /// The same on a store of the caller's (a PostgreSQL one, say).
  explicit Running(std::unique_ptr<Store> store, const std::string& access_token = "",
                   const std::function<void(HttpServerOptions&)>& adjust = {},
                   const std::function<void(ServiceOptions&)>& adjust_service = {}) {
    store_ = std::move(store);
    ServiceOptions options;
    options.candidates = 10;
    if (adjust_service) adjust_service(options);
    service_ = std::make_unique<Service>(*store_, options);
    HttpServerOptions http;
    http.host = "127.0.0.1";
    http.port = 0;
    http.max_connections = 8;
    http.access_token = access_token;
    if (adjust) adjust(http);
    server_ = std::make_unique<HttpServer>(*service_, http);
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->listen(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(60, 0);
  }
  ~Running() {
    server_->stop();
    thread_.join();
  }
  Store& store() { return *store_; }
  Service& service() { return *service_; }
  httplib::Client& client() { return *client_; }
  int port() const { return port_; }

  /// Sends a request; returns (status, parsed body). The body of every answer must be JSON.
  std::pair<int, json> call(const std::string& method, const std::string& path, const std::string& body = "") {
    httplib::Result r = method == "GET" ? client_->Get(path.c_str())
                        : method == "DELETE" ? client_->Delete(path.c_str())
                                             : client_->Post(path.c_str(), body, "application/json");
    if (!r) return {-1, json()};
    const json parsed = json::parse(r->body, nullptr, false);
    EXPECT_FALSE(parsed.is_discarded()) << method << " " << path << ": not JSON: " << r->body.substr(0, 200);
    EXPECT_NE(r->get_header_value("Content-Type").find("application/json"), std::string::npos) << path;
    return {r->status, parsed};
  }
  std::pair<int, json> post(const std::string& path, const json& body) { return call("POST", path, body.dump()); }

 private:
  std::unique_ptr<Store> store_;
  std::unique_ptr<Service> service_;
  std::unique_ptr<HttpServer> server_;
  std::thread thread_;
  int port_ = 0;
  std::unique_ptr<httplib::Client> client_;
};

/// Counts of the store's tables, to check that a rejected request stored nothing.
inline std::vector<std::int64_t> counts(Store& store) {
  std::vector<std::int64_t> out;
  for (const char* table : {"sessions", "candidates", "events", "models", "study", "cross_scores"})
    out.push_back(store.count(table));
  return out;
}

inline void expect_error(const std::pair<int, json>& r, int status, const std::string& field = "") {
  EXPECT_EQ(r.first, status) << r.second.dump();
  ASSERT_TRUE(r.second.contains("error")) << r.second.dump();
  EXPECT_EQ(r.second["error"]["status"], status);
  EXPECT_FALSE(r.second["error"]["message"].get<std::string>().empty());
  if (!field.empty()) {
    EXPECT_EQ(r.second["error"].value("field", ""), field) << r.second.dump();
  }
}

inline std::string create_default(Running& server, const std::string& user = "alice", int seed = 1) {
  const auto r = server.post("/api/sessions", {{"user", user}, {"scene", "default"}, {"candidates", 10}, {"seed", seed}});
  EXPECT_EQ(r.first, 201) << r.second.dump();
  return r.second.value("id", "");
}

inline json ranking(Running& server, const std::string& id, int task = 0) {
  return server.call("GET", "/api/sessions/" + id + "/tasks/" + std::to_string(task) + "/ranking").second["ranking"];
}

/// Starts `coactive serve` on a free port (with `scene` for its default session when given);
/// returns its pid and port.
inline std::pair<pid_t, int> start_cli_server(const std::string& db, const std::string& scene = "default") {
  int out[2];
  EXPECT_EQ(pipe(out), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    close(out[1]);
    execl(COACTIVE_CLI_PATH, COACTIVE_CLI_PATH, "serve", "--port", "0", "--db", db.c_str(), "--candidates", "10",
          "--synchronous", "normal", "--scene", scene.c_str(), "--json", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  close(out[0]);
  const json started = json::parse(line, nullptr, false);
  EXPECT_FALSE(started.is_discarded()) << line;
  return {pid, started.is_discarded() ? 0 : started.value("port", 0)};
}

/// Ends a server started by start_cli_server with the test, whatever fails.
struct StopOnExit {
  pid_t pid;
  ~StopOnExit() {
    int status = 0;
    kill(pid, SIGTERM);
    waitpid(pid, &status, 0);
  }
};

}  // namespace server_testing
}  // namespace coactive
