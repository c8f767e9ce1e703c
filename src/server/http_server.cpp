#include "coactive/server/http_server.h"

#include <httplib.h>
#include <zlib.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "guarded_server.h"

namespace coactive {
namespace {

/// The page served at "/" when there is no web directory: what the server is and its API.
const char* const kBuiltinPage = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>coactive</title>
<style>body{font-family:sans-serif;max-width:50em;margin:2em auto;padding:0 1em}code{background:#eee;padding:0 .2em}</style>
</head><body>
<h1>coactive</h1>
<p>The coactive learning server: teach the robot how you like objects moved by re-ranking its
candidate trajectories or correcting one waypoint. The browser interface is not installed
(start the server with <code>--web DIR</code>); the JSON API is described in docs/api.md.</p>
<h2>Sessions</h2><ul id="sessions"><li>loading…</li></ul>
<h2>Routes</h2><ul id="routes"></ul>
<script>
const token = new URLSearchParams(location.search).get('token');
const headers = token ? {headers: {Authorization: 'Bearer ' + token}} : {};
fetch('/api', headers).then(r => r.json()).then(d => {
  document.getElementById('routes').innerHTML = d.routes.map(r => '<li><code>' + r + '</code></li>').join('');
});
fetch('/api/sessions', headers).then(r => r.json()).then(d => {
  document.getElementById('sessions').innerHTML = d.sessions.length ? d.sessions.map(s =>
    '<li><a href="/api/sessions/' + s.id + (token ? '?token=' + encodeURIComponent(token) : '') + '">' + s.id + '</a>: ' + s.user + ', task ' + s.current_task +
    ' of ' + s.tasks + ', ' + s.events + ' events</li>').join('') : '<li>none</li>';
});
</script>
</body></html>
)html";

// Compression. The HTTP library compresses a body by its content type alone and prefers
// brotli at its slowest quality: a second to compress the interface's script, tens of
// milliseconds per trajectory document. It leaves alone a content type it does not list, such
// as one naming its charset, so the server gives JSON and scripts their charset and gzips them
// itself (zlib's default level, a few milliseconds), when the client accepts gzip. A text/
// type it always compresses, charset or not (the pages, the style sheet, CSV): for those the
// request's Accept-Encoding loses its brotli before the library reads it (without_brotli), so
// that the library gzips them too (8 ms against 1 ms for the 6 KB style sheet).

std::string lowercase(std::string text);

/// `accept` (an Accept-Encoding value) without every entry in which "br" appears, in any case
/// (the library picks brotli wherever the two letters appear: "br", "x-br", "brotli").
std::string without_brotli(const std::string& accept) {
  std::string kept;
  for (const std::string& entry : detail::header_list(accept))
    if (lowercase(entry).find("br") == std::string::npos) kept += (kept.empty() ? "" : ", ") + entry;
  return kept;
}

bool accepts_gzip(const httplib::Request& req) {
  return req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos;
}

std::string gzip(const std::string& bytes) {
  z_stream stream{};
  if (deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib: deflateInit2 failed");
  std::string out(deflateBound(&stream, static_cast<uLong>(bytes.size())), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  if (status != Z_STREAM_END) throw std::runtime_error("zlib: deflate did not finish");
  return out;
}

constexpr std::size_t kCompressFrom = 1024;  // bytes: smaller bodies go as they are
constexpr const char* kJson = "application/json; charset=utf-8";

void set_body(const httplib::Request& req, httplib::Response& res, const std::string& body, const std::string& type,
              bool compressible) {
  if (compressible) res.set_header("Vary", "Accept-Encoding");
  if (compressible && body.size() >= kCompressFrom && accepts_gzip(req)) {
    res.set_header("Content-Encoding", "gzip");
    res.set_content(gzip(body), type.c_str());
  } else {
    res.set_content(body, type.c_str());
  }
}

void send(const httplib::Request& req, const ApiResponse& response, httplib::Response& res) {
  res.status = response.status;
  for (const auto& [key, value] : response.headers) res.set_header(key, value);
  if (response.content_type == "application/json")
    set_body(req, res, response.body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n", kJson, true);
  else
    set_body(req, res, response.raw, response.content_type, false);  // text/* (CSV) the library compresses
}

/// Equality of two strings in a time that depends on their lengths only.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  return difference == 0;
}

/// The token a request presents: the Authorization header's "Bearer TOKEN" (the scheme in any
/// case, RFC 7235), else the token query parameter; empty when none.
std::string presented_token(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kBearer = "bearer ";
  bool bearer = header.size() > kBearer.size();
  for (std::size_t i = 0; bearer && i < kBearer.size(); ++i)
    bearer = std::tolower(static_cast<unsigned char>(header[i])) == kBearer[i];
  if (bearer) return header.substr(kBearer.size());
  return req.has_param("token") ? req.get_param_value("token") : std::string();
}

/// The session a path is under: "/api/sessions/ID" and "/api/sessions/ID/...".
std::optional<std::string> session_of_path(const std::string& path) {
  constexpr std::string_view kPrefix = "/api/sessions/";
  if (path.rfind(kPrefix, 0) != 0) return std::nullopt;
  const std::string rest = path.substr(kPrefix.size());
  const std::string id = rest.substr(0, rest.find('/'));
  if (id.empty()) return std::nullopt;
  return id;
}

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

/// The name part of a Host header: "[::1]:8080" -> "[::1]", "localhost:8080" -> "localhost".
std::string host_name(const std::string& header) {
  if (!header.empty() && header.front() == '[') {
    const auto close = header.find(']');
    return lowercase(close == std::string::npos ? header : header.substr(0, close + 1));
  }
  const auto colon = header.find(':');
  return lowercase(colon == std::string::npos ? header : header.substr(0, colon));
}

bool is_wildcard_host(const std::string& host) { return host.empty() || host == "0.0.0.0" || host == "::" || host == "*"; }

bool is_write(const std::string& method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}


}  // namespace

bool is_loopback_host(const std::string& host) {
  const std::string h = lowercase(host);
  return h == "localhost" || h == "::1" || h == "[::1]" || h.rfind("127.", 0) == 0;
}

std::string trusted_proxy_problem(const std::string& text) {
  if (detail::AddressRange::parse(text)) return "";
  return "'" + text + "' is not an IP address or a range (ADDRESS/PREFIX, as 10.0.0.0/8)";
}

std::string access_token_problem(const std::string& token) {
  if (token.size() < 8) return "an access token needs at least 8 characters";
  for (const char c : token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.' && c != '_' && c != '~')
      return "an access token may hold letters, digits and - . _ ~ only";
  return "";
}

/// Token buckets of request rates, one per client address.
class RateLimiter {
 public:
  RateLimiter(double rate, double burst) : rate_(rate), burst_(burst) {}
  /// Takes one request's token of `client`; false when its bucket is empty.
  bool take(const std::string& client) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    if (buckets_.size() > 100000) forget_rested(now);
    auto [it, fresh] = buckets_.try_emplace(client, Bucket{burst_, now});
    Bucket& b = it->second;
    if (!fresh) {
      b.tokens = std::min(burst_, b.tokens + rate_ * std::chrono::duration<double>(now - b.last).count());
      b.last = now;
    }
    if (b.tokens < 1.0) return false;
    b.tokens -= 1.0;
    return true;
  }

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point last;
  };
  /// A bound on memory: forgets the clients whose buckets have filled up again (the same as
  /// a client not seen yet), then, if as many are still spending, every client.
  void forget_rested(std::chrono::steady_clock::time_point now) {
    std::erase_if(buckets_, [&](const auto& entry) {
      return entry.second.tokens + rate_ * std::chrono::duration<double>(now - entry.second.last).count() >= burst_;
    });
    if (buckets_.size() > 100000) buckets_.clear();
  }
  double rate_, burst_;
  std::mutex mutex_;
  std::map<std::string, Bucket> buckets_;
};

struct HttpServer::Impl {
  Service& service;
  HttpServerOptions options;
  std::vector<detail::AddressRange> proxies;  ///< trusted proxies
  detail::GuardedServer server;
  RateLimiter rates;
  int port = -1;
  std::atomic<int> listen_socket{-1};
  /// Gzipped static files by path, with the bytes they were made from (a changed file is
  /// compressed again).
  std::mutex compressed_mutex;
  std::map<std::string, std::pair<std::string, std::string>> compressed;

  std::string compressed_file(const std::string& path, const std::string& bytes) {
    std::lock_guard lock(compressed_mutex);
    auto& [source, zipped] = compressed[path];
    if (source != bytes || zipped.empty()) {
      source = bytes;
      zipped = gzip(bytes);
    }
    return zipped;
  }

  static detail::ConnectionLimits limits(const HttpServerOptions& o, const std::vector<detail::AddressRange>& proxies) {
    detail::ConnectionLimits limits;
    limits.max_connections = o.max_connections;
    limits.max_connections_per_client = o.max_connections_per_client;
    limits.request_deadline = o.request_deadline;
    limits.uncapped = proxies;
    return limits;
  }
  Impl(Service& s, HttpServerOptions o)
      : service(s),
        options(std::move(o)),
        proxies(detail::parse_ranges(options.trusted_proxies)),
        server(limits(options, proxies)),
        rates(options.requests_per_second, options.request_burst) {}

  /// Every value of a header the request has, joined by commas (a proxy may add a line of its
  /// own instead of appending to the client's).
  static std::string joined_header(const httplib::Request& req, const char* name) {
    std::string all;
    for (std::size_t i = 0, n = req.get_header_value_count(name); i < n; ++i) {
      if (i > 0) all.push_back(',');
      all.append(req.get_header_value(name, i));
    }
    return all;
  }
  bool from_trusted_proxy(const httplib::Request& req) const { return detail::in_any(proxies, req.remote_addr); }
  /// The client the request rate counts: the connection's address, or behind a trusted proxy
  /// the one X-Forwarded-For names.
  std::string client_of(const httplib::Request& req) const {
    return detail::forwarded_client(req.remote_addr, joined_header(req, "X-Forwarded-For"), proxies);
  }
  /// The host the request was sent to: its Host header, or behind a trusted proxy the
  /// X-Forwarded-Host it passes on.
  std::string host_of(const httplib::Request& req) const {
    if (from_trusted_proxy(req))
      if (std::string forwarded = detail::last_entry(joined_header(req, "X-Forwarded-Host")); !forwarded.empty())
        return forwarded;
    return req.get_header_value("Host");
  }

  /// Why a request may not reach the routes (the Host, Origin and Content-Type rules), or
  /// nothing.
  std::optional<ApiResponse> refused(const httplib::Request& req) const {
    const std::string host_header = host_of(req);
    if (!host_header.empty()) {
      const std::string name = host_name(host_header);
      const auto& allowed = options.allowed_hosts;
      const bool listed = std::find_if(allowed.begin(), allowed.end(), [&](const std::string& a) {
                            return lowercase(a) == name;
                          }) != allowed.end();
      const bool ok = is_loopback_host(options.host) ? is_loopback_host(name) || listed
                      : is_wildcard_host(options.host) ? allowed.empty() || listed || is_loopback_host(name)
                                                        : name == lowercase(options.host) || listed;
      if (!ok)
        return error_response(403,
                              "this server does not answer for the host '" + name +
                                  "' (its own address and --allow-host names only: a guard against DNS rebinding)",
                              "Host");
    }
    if (!is_write(req.method)) return std::nullopt;
    if (req.has_header("Origin")) {
      const std::string origin = lowercase(req.get_header_value("Origin"));
      const std::string own = lowercase(host_header);
      if (own.empty() || (origin != "http://" + own && origin != "https://" + own))
        return error_response(403, "a write from another site ('" + origin + "') is refused", "Origin");
    }
    // The body is not read yet (this runs before the routes): a body is announced by its length
    // or a chunked transfer.
    const std::string length = req.get_header_value("Content-Length");
    if ((!length.empty() && length != "0") || req.has_header("Transfer-Encoding")) {
      const std::string type = lowercase(req.get_header_value("Content-Type"));
      const std::string media = type.substr(0, type.find(';'));
      if (media.find_first_not_of(' ') == std::string::npos ||
          media.substr(media.find_first_not_of(' '), 16) != "application/json")
        return error_response(415, "a request body must be JSON, sent with 'Content-Type: application/json'",
                              "Content-Type");
    }
    return std::nullopt;
  }

  /// The library's limits and pool: the body limit, one worker per connection allowed (a slow
  /// client holds a worker, not the server) and a few more to answer 503 beyond them at once.
  /// Without SO_REUSEPORT (the library's default), so that a second server on the same port
  /// fails to bind instead of sharing the clients. The listening socket is kept to raise its
  /// backlog once bound.
  void configure_connections() {
    server.set_payload_max_length(options.max_body_bytes);
    const std::size_t threads = std::max<std::size_t>(1, options.max_connections) + 8;
    server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    // No Nagle delay: an answer's headers and body are separate writes, and waiting for the
    // client's delayed acknowledgement of the first held every answer back by 40 ms.
    server.set_tcp_nodelay(true);
    server.set_socket_options([this](socket_t socket) {
      int yes = 1;
      setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<void*>(&yes), sizeof(yes));
      listen_socket = socket;
    });
  }

  /// Before the routes: requests refused by the Host, Origin and Content-Type rules, and API
  /// requests beyond the address's rate, are answered here.
  httplib::Server::HandlerResponse pre_route(const httplib::Request& req, httplib::Response& res) {
    // The library hands the routes a request it owns and keeps (not a const object): its
    // Accept-Encoding may be edited here, before the library compresses the answer.
    for (auto [it, end] = req.headers.equal_range("Accept-Encoding"); it != end; ++it)
      if (lowercase(it->second).find("br") != std::string::npos)
        const_cast<std::string&>(it->second) = without_brotli(it->second);
    // A request without a body is read whole by now: what remains is answering it (a static
    // file is written under the answer deadline; a route's handler lifts it while it runs).
    if (!is_write(req.method) || req.method == "DELETE") detail::GuardedServer::answering();
    if (auto refusal = refused(req)) {
      send(req, *refusal, res);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.path.rfind("/api", 0) == 0 && !rates.take(client_of(req))) {
      ApiResponse slow = error_response(429, "too many requests from this address: slow down", "");
      slow.headers["Retry-After"] = "1";
      send(req, slow, res);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }

  /// With an access token: the answer to a request that does not present it, or nothing. The
  /// operator's token reaches every route; a participant's key (a session's participant_key)
  /// reaches that session's routes and GET /api only.
  std::optional<ApiResponse> denied(const httplib::Request& req) const {
    const std::string& token = options.access_token;
    if (token.empty()) return std::nullopt;
    const std::string presented = presented_token(req);
    if (same_secret(presented, token)) return std::nullopt;
    const auto participant = service.session_of_participant_key(presented);
    const auto path_session = session_of_path(req.path);
    // Not the operator's acts on it: deleting it or taking its archive.
    const bool operator_only = req.method == "DELETE" || req.path.ends_with("/archive");
    const bool own = participant && !operator_only &&
                     ((path_session && *path_session == *participant) || (req.path == "/api" && req.method == "GET"));
    if (own) return std::nullopt;
    ApiResponse denial =
        participant ? error_response(403, "a participant's link reaches its own session only", "Authorization")
                    : error_response(401,
                                     "this server needs its access token: send the header 'Authorization: Bearer "
                                     "TOKEN' or add ?token=TOKEN",
                                     "Authorization");
    if (!participant) denial.headers["WWW-Authenticate"] = "Bearer realm=\"coactive\"";
    return denial;
  }

  /// An API request, answered by the service (the query without the token).
  void serve_api(const httplib::Request& req, httplib::Response& res) {
    detail::GuardedServer::handling();  // the service's work has no deadline (sampling may take a while)
    if (const auto denial = denied(req)) {
      send(req, *denial, res);
      return;
    }
    const std::string& token = options.access_token;
    std::map<std::string, std::string> query;
    for (const auto& [key, value] : req.params)
      if (token.empty() || key != "token") query[key] = value;
    send(req, service.handle(req.method, req.path, req.body, query), res);
  }

  /// The API under /api for every method, and the web directory (or the built-in page) at /.
  void add_routes() {
    auto api = [this](const httplib::Request& req, httplib::Response& res) { serve_api(req, res); };
    const std::string pattern = R"(/api(/.*)?)";
    server.Get(pattern, api);
    server.Post(pattern, api);
    server.Put(pattern, api);
    server.Delete(pattern, api);
    server.Patch(pattern, api);
    if (!options.web_dir.empty()) {
      if (!server.set_mount_point("/", options.web_dir.string()))
        throw std::runtime_error(options.web_dir.string() + ": --web: not a directory");
      // Scripts with their charset, gzipped here once per file version (see set_body).
      server.set_file_extension_and_mimetype_mapping("js", "application/javascript; charset=utf-8");
      server.set_file_request_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (res.get_header_value("Content-Type").rfind("application/javascript", 0) != 0 || !accepts_gzip(req) ||
            req.has_header("Range"))
          return;
        res.set_header("Vary", "Accept-Encoding");
        res.set_header("Content-Encoding", "gzip");
        res.body = compressed_file(req.path, res.body);
      });
    } else {
      server.Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(kBuiltinPage, "text/html; charset=utf-8");
      });
    }
  }

  /// Every error the library produces itself (unknown route, body too large, bad request
  /// line, a request not delivered in time) gets the JSON error body too.
  void answer_library_error(const httplib::Request& req, httplib::Response& res) const {
    if (!res.body.empty()) return;
    if (detail::GuardedServer::request_expired()) {  // a slow client: the connection ends after this
      detail::GuardedServer::answering();  // time to write the answer
      res.status = 408;
      std::ostringstream text;
      text << "the request was not delivered within " << options.request_deadline << " s";
      send(req, error_response(408, text.str()), res);
      return;
    }
    std::string message;
    switch (res.status) {
      case 404: message = "no route " + req.method + " " + req.path; break;
      case 413:
        message = "request body over the limit of " + std::to_string(options.max_body_bytes) + " bytes";
        break;
      case 400: message = "malformed HTTP request"; break;
      default: message = "HTTP error " + std::to_string(res.status); break;
    }
    send(req, error_response(res.status, message), res);
  }

  /// An exception out of a handler: 500 with its message.
  static void answer_exception(const httplib::Request& req, httplib::Response& res, std::exception_ptr error) {
    std::string message = "internal error";
    try {
      if (error) std::rethrow_exception(error);
    } catch (const std::exception& e) {
      message += std::string(": ") + e.what();
    } catch (...) {
    }
    send(req, error_response(500, message), res);
  }
};

HttpServer::HttpServer(Service& service, HttpServerOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {
  if (!impl_->options.access_token.empty())
    if (const std::string problem = access_token_problem(impl_->options.access_token); !problem.empty())
      throw std::invalid_argument(problem);
  Impl* impl = impl_.get();
  httplib::Server& server = impl->server;
  impl->configure_connections();
  server.set_pre_routing_handler(
      [impl](const httplib::Request& req, httplib::Response& res) { return impl->pre_route(req, res); });
  server.set_post_routing_handler(
      [](const httplib::Request&, httplib::Response&) { detail::GuardedServer::answering(); });
  impl->add_routes();
  server.set_error_handler(
      [impl](const httplib::Request& req, httplib::Response& res) { impl->answer_library_error(req, res); });
  server.set_exception_handler(Impl::answer_exception);
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::bind() {
  Impl& impl = *impl_;
  if (impl.options.port == 0) {
    impl.port = impl.server.bind_to_any_port(impl.options.host);
    if (impl.port < 0) throw std::runtime_error("cannot bind " + impl.options.host + " to a free port");
  } else {
    if (!impl.server.bind_to_port(impl.options.host, impl.options.port))
      throw std::runtime_error("cannot listen on " + impl.options.host + ":" + std::to_string(impl.options.port) +
                               " (another server holds that port, or it is not an address of this machine)");
    impl.port = impl.options.port;
  }
  // The library listens with a backlog of 5; listen() again on the bound socket raises it.
  if (impl.listen_socket >= 0) ::listen(impl.listen_socket, impl.options.listen_backlog);
  return impl.port;
}

void HttpServer::listen() { impl_->server.listen_after_bind(); }

void HttpServer::stop() {
  if (impl_ && impl_->server.is_running()) impl_->server.stop();
}

int HttpServer::port() const { return impl_->port; }

}  // namespace coactive
