// Behind a reverse proxy: which client a request counts as, and which host it was sent to
// (docs/api.md, *Behind a proxy*).
#include <sys/socket.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/server/http_server.h"
#include "test_support.h"
#include "running_server.h"

namespace coactive {
namespace {

using server_testing::Running;

/// The status of GET /api sent with these headers.
int get_status(Running& server, const httplib::Headers& headers) {
  auto r = server.client().Get("/api", headers);
  return r ? r->status : -1;
}

httplib::Headers forwarded_for(const std::string& value) { return {{"X-Forwarded-For", value}}; }

void small_buckets(HttpServerOptions& http) {
  http.requests_per_second = 0.001;  // no token comes back during the test
  http.request_burst = 3;
}

TEST(ServerBehindProxy, TheRateCountsTheClientATrustedProxyNames) {
  testing::TempDir dir;
  Running server(dir.path() / "proxy.db", "", [](HttpServerOptions& http) {
    small_buckets(http);
    http.trusted_proxies = {"127.0.0.1"};
  });
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get_status(server, forwarded_for("203.0.113.5")), 200) << i;
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.5")), 429);
  // Another client behind the same proxy has a bucket of its own...
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.6")), 200);
  // ...and a client that writes an address of its own before the proxy's entry is still
  // itself (the rightmost entry the trusted proxy appended), as with a port or as IPv4-mapped.
  EXPECT_EQ(get_status(server, forwarded_for("198.51.100.77, 203.0.113.5")), 429);
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.5:40112")), 429);
  EXPECT_EQ(get_status(server, forwarded_for("::ffff:203.0.113.5")), 429);
  // Two header lines (a proxy that adds its own): the last value is the proxy's.
  EXPECT_EQ(get_status(server, {{"X-Forwarded-For", "192.0.2.200"}, {"X-Forwarded-For", "203.0.113.5"}}), 429);
  // The proxy's own requests (no header) count as the proxy.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get_status(server, {}), 200) << i;
  EXPECT_EQ(get_status(server, {}), 429);
}

TEST(ServerBehindProxy, ProxiesInARangeAndChainsOfThem) {
  testing::TempDir dir;
  Running server(dir.path() / "chain.db", "", [](HttpServerOptions& http) {
    small_buckets(http);
    http.trusted_proxies = {"127.0.0.0/8", "10.1.0.0/16"};
  });
  // Client, then two proxies of the chain: the client is the rightmost untrusted entry.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get_status(server, forwarded_for("203.0.113.9, 10.1.4.2")), 200) << i;
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.9")), 429);
  EXPECT_EQ(get_status(server, forwarded_for("10.2.0.1, 10.1.4.2")), 200);  // 10.2 is outside the range: a client
  EXPECT_EQ(get_status(server, forwarded_for("198.51.100.1, 10.2.0.1, 10.1.4.2")), 200);
  EXPECT_EQ(get_status(server, forwarded_for("10.2.0.1")), 200);
  EXPECT_EQ(get_status(server, forwarded_for("10.2.0.1")), 429);
}

TEST(ServerBehindProxy, AMappedRangeNamesTheIpv4Proxies) {
  testing::TempDir dir;
  Running server(dir.path() / "mapped.db", "", [](HttpServerOptions& http) {
    small_buckets(http);
    http.trusted_proxies = {"::ffff:127.0.0.0/104"};  // 127.0.0.0/8
  });
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get_status(server, forwarded_for("203.0.113.21")), 200) << i;
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.21")), 429);
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.22")), 200);
}

TEST(ServerBehindProxy, AnUntrustedPeerCannotNameAnotherClient) {
  testing::TempDir dir;
  Running server(dir.path() / "plain.db", "", [](HttpServerOptions& http) {
    small_buckets(http);
    http.trusted_proxies = {"192.0.2.1"};  // not the test's address
  });
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get_status(server, forwarded_for("203.0.113." + std::to_string(i))), 200);
  EXPECT_EQ(get_status(server, forwarded_for("203.0.113.50")), 429);  // every request is 127.0.0.1's
}

TEST(ServerBehindProxy, TheHostIsTheOneTheProxyWasAsked) {
  testing::TempDir dir;
  auto allow = [](bool trusted) {
    return [trusted](HttpServerOptions& http) {
      http.allowed_hosts = {"lab.example"};
      if (trusted) http.trusted_proxies = {"::1", "127.0.0.1"};
    };
  };
  Running behind(dir.path() / "behind.db", "", allow(true));
  Running direct(dir.path() / "direct.db", "", allow(false));
  const nlohmann::json bad = {{"tasks", "not a list"}};
  auto post = [&](Running& server, const httplib::Headers& headers) {
    auto r = server.client().Post("/api/sessions", headers, bad.dump(), "application/json");
    return r ? r->status : -1;
  };
  // A browser on https://lab.example, through the proxy (which sends Host: 127.0.0.1:PORT).
  const httplib::Headers browser = {{"X-Forwarded-Host", "lab.example"}, {"Origin", "https://lab.example"}};
  EXPECT_EQ(post(behind, browser), 400);  // past the Host and Origin rules, to the route
  EXPECT_EQ(post(direct, browser), 403);  // the header is ignored: the Origin is another site
  // The name a proxy was asked under must still be one the server answers for.
  EXPECT_EQ(get_status(behind, {{"X-Forwarded-Host", "evil.example"}}), 403);
  EXPECT_EQ(get_status(behind, {{"X-Forwarded-Host", "lab.example:443"}}), 200);
  EXPECT_EQ(get_status(direct, {{"X-Forwarded-Host", "evil.example"}}), 200);
}

TEST(ServerBehindProxy, AProxyIsNotCappedPerClient) {
  testing::TempDir dir;
  auto cap = [](bool trusted) {
    return [trusted](HttpServerOptions& http) {
      http.max_connections_per_client = 1;
      if (trusted) http.trusted_proxies = {"127.0.0.1"};
    };
  };
  for (const bool trusted : {true, false}) {
    Running server(dir.path() / (trusted ? "t.db" : "u.db"), "", cap(trusted));
    httplib::Client held("127.0.0.1", server.port());  // a kept-alive connection: holds its slot
    held.set_keep_alive(true);
    ASSERT_EQ(held.Get("/api")->status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(get_status(server, {}), trusted ? 200 : 429) << (trusted ? "trusted" : "untrusted");
  }
}

TEST(ServerBehindProxy, ATrustedProxyMustBeAnAddressOrARange) {
  EXPECT_EQ(trusted_proxy_problem("10.0.0.0/8"), "");
  EXPECT_EQ(trusted_proxy_problem("::1"), "");
  EXPECT_EQ(trusted_proxy_problem("fd00::/8"), "");
  EXPECT_EQ(trusted_proxy_problem("192.0.2.7/32"), "");
  EXPECT_EQ(trusted_proxy_problem("10.0.0.0/33"),
            "'10.0.0.0/33' is not an IP address or a range (ADDRESS/PREFIX, as 10.0.0.0/8)");
  EXPECT_NE(trusted_proxy_problem("proxy.lab.example"), "");
  EXPECT_NE(trusted_proxy_problem("10.0.0.0/"), "");
  EXPECT_NE(trusted_proxy_problem("10.0.0.0/-1"), "");
  EXPECT_NE(trusted_proxy_problem(""), "");
  // IPv4-mapped ranges count IPv6 bits: ::ffff:10.0.0.0/104 is 10.0.0.0/8.
  EXPECT_EQ(trusted_proxy_problem("::ffff:10.0.0.0/104"), "");
  EXPECT_EQ(trusted_proxy_problem("::ffff:0:0/96"), "");
  EXPECT_NE(trusted_proxy_problem("::ffff:10.0.0.0/95"), "");
  EXPECT_NE(trusted_proxy_problem("::ffff:10.0.0.0/129"), "");
  testing::TempDir dir;
  SqliteStore store(dir.path() / "s.db", StoreOptions{"normal"});
  Service service(store, ServiceOptions{});
  HttpServerOptions http;
  http.trusted_proxies = {"10.0.0.0/8", "nope"};
  EXPECT_THROW(HttpServer(service, http), std::invalid_argument);
}

}  // namespace
}  // namespace coactive
