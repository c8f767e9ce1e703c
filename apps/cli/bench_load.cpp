// `coactive bench load`: a crowd against real `coactive serve` processes over HTTP. Starts the
// servers (one on a scratch SQLite file, or several on one PostgreSQL database), creates the
// sessions, then has many clients send re-rank feedback at once and times each answer (the new
// ranking), against one client alone in the same run. May kill a server mid-run and then
// checks that every acknowledged event is in the store.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/store/postgres_store.h"
#include "coactive/store/store.h"
#include "commands.h"

// After Eigen (through commands.h): the resolver header it brings defines _res, a name Eigen uses.
#include <httplib.h>

namespace coactive::cli {
namespace {

using Clock = std::chrono::steady_clock;


/// One `coactive serve` child process: its pid and port, its stdout drained in the background.
struct ServerProcess {
  pid_t pid = 0;
  int port = 0;
  std::thread drain;
};

/// Starts `coactive serve` (this same executable) on a free port with limits opened for one
/// client address that stands for a crowd; returns once it has printed its address.
void start_server(ServerProcess& server, const std::string& db, const BenchLoadOptions& options,
                  const std::filesystem::path& log) {
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("bench load: pipe failed");
  const std::string connections = std::to_string(options.clients + 32);
  const std::string sessions = std::to_string(options.sessions + 16);
  const std::string candidates = std::to_string(options.candidates);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("bench load: fork failed");
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    close(out[1]);
    if (std::FILE* err = std::fopen(log.c_str(), "a")) dup2(fileno(err), STDERR_FILENO);
    execl("/proc/self/exe", "coactive", "serve", "--port", "0", "--json", "--db", db.c_str(), "--candidates",
          candidates.c_str(), "--synchronous", options.synchronous.c_str(), "--no-default-session", "--max-connections",
          connections.c_str(), "--max-connections-per-client", connections.c_str(), "--requests-per-second", "1000000",
          "--max-sessions", sessions.c_str(), "--threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  const nlohmann::json started = nlohmann::json::parse(line, nullptr, false);
  if (started.is_discarded() || !started.contains("port")) {
    close(out[0]);
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    throw std::runtime_error("bench load: the server did not start (its messages: " + log.string() + ")");
  }
  server.pid = pid;
  server.port = started["port"].get<int>();
  server.drain = std::thread([fd = out[0]] {
    char buffer[4096];
    while (read(fd, buffer, sizeof buffer) > 0) {
    }
    close(fd);
  });
}

void stop_server(ServerProcess& server, int signal) {
  if (server.pid > 0) {
    kill(server.pid, signal);
    waitpid(server.pid, nullptr, 0);
    server.pid = 0;
  }
  if (server.drain.joinable()) server.drain.join();
}

/// What the clients share: every session's id and the last ranking seen of it (the candidate
/// ranked last is the next one chosen, so that it is rarely the top).
struct Sessions {
  std::vector<std::string> ids;
  std::vector<std::string> last_ranked;
  std::vector<std::size_t> acknowledged;  ///< re-rank events answered 200
  std::mutex mutex;
};

std::unique_ptr<httplib::Client> client_for(int port) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_keep_alive(true);
  client->set_tcp_nodelay(true);
  client->set_connection_timeout(30, 0);
  client->set_read_timeout(60, 0);
  client->set_write_timeout(60, 0);
  return client;
}

/// Latencies (s) and answers by status of one phase.
struct Phase {
  std::vector<double> latency;
  std::map<int, std::size_t> statuses;  ///< 0: no answer (connection failed)
  double seconds = 0.0;
  std::size_t resent = 0;  ///< requests in flight to the killed server, sent again to another
};

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size()))) - 1;
  return values[std::min(k, values.size() - 1)];
}

/// `requests` re-rank requests from `clients` clients at once, client i talking to server i
/// mod servers (a load balancer's round robin), each on a random session (seeded per client).
/// After `kill_after` requests (0: never), server 0 is killed with SIGKILL and its clients move on
/// to the next server.
/// With `think` > 0 s each client waits between its requests (uniform in [0.5, 1.5] think, as a
/// person reads the new ranking): an offered load of about clients / think requests per second
/// instead of as many as the servers answer.
Phase run_phase(Sessions& sessions, std::vector<ServerProcess>& servers, std::size_t clients, std::size_t requests,
                std::uint64_t seed, std::size_t kill_after, double think) {
  Phase phase;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> killed{false};
  std::atomic<std::size_t> resent{0};
  std::mutex merge;
  const auto start = Clock::now();
  auto work = [&](std::size_t c) {
    Rng rng(derive_seed(seed, c));
    std::size_t server = c % servers.size();
    auto client = client_for(servers[server].port);
    std::vector<double> latency;
    std::map<int, std::size_t> statuses;
    for (std::size_t k = next++; k < requests; k = next++) {
      if (think > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(uniform(rng, 0.5, 1.5) * think));
      if (kill_after > 0 && k == kill_after && !killed.exchange(true)) stop_server(servers[0], SIGKILL);
      if (killed && server == 0 && servers.size() > 1) {
        server = 1 + c % (servers.size() - 1);
        client = client_for(servers[server].port);
      }
      const auto s = static_cast<std::size_t>(uniform(rng, 0.0, static_cast<double>(sessions.ids.size())));
      std::string chosen;
      {
        const std::lock_guard<std::mutex> lock(sessions.mutex);
        chosen = sessions.last_ranked[s];
      }
      const std::string body = nlohmann::json{{"chosen", chosen}}.dump();
      const std::string path = "/api/sessions/" + sessions.ids[s] + "/tasks/0/rerank";
      const auto sent = Clock::now();
      auto answer = client->Post(path, body, "application/json");
      if (!answer && killed && server == 0 && servers.size() > 1) {
        // In flight to the killed server: sent again to another, as a load balancer would
        // (not acknowledged, so nothing may be counted lost for it).
        ++resent;
        server = 1 + c % (servers.size() - 1);
        client = client_for(servers[server].port);
        answer = client->Post(path, body, "application/json");
      }
      const double seconds = seconds_since(sent);
      const int status = answer ? answer->status : 0;
      ++statuses[status];
      if (status == 200) {
        latency.push_back(seconds);
        const nlohmann::json doc = nlohmann::json::parse(answer->body, nullptr, false);
        const std::lock_guard<std::mutex> lock(sessions.mutex);
        ++sessions.acknowledged[s];
        if (!doc.is_discarded() && doc.contains("ranking") && !doc["ranking"].empty())
          sessions.last_ranked[s] = doc["ranking"].back()["id"].get<std::string>();
      }
    }
    const std::lock_guard<std::mutex> lock(merge);
    phase.latency.insert(phase.latency.end(), latency.begin(), latency.end());
    for (const auto& [status, count] : statuses) phase.statuses[status] += count;
  };
  std::vector<std::thread> threads;
  for (std::size_t c = 0; c < clients; ++c) threads.emplace_back(work, c);
  for (std::thread& t : threads) t.join();
  phase.seconds = seconds_since(start);
  phase.resent = resent;
  return phase;
}

/// Creates the sessions through the servers (two clients at once per core's worth of work).
void create_sessions(Sessions& sessions, const std::vector<ServerProcess>& servers, const BenchLoadOptions& options) {
  sessions.ids.resize(options.sessions);
  sessions.last_ranked.resize(options.sessions);
  sessions.acknowledged.assign(options.sessions, 0);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::string failure;
  std::mutex mutex;
  auto work = [&](std::size_t c) {
    auto client = client_for(servers[c % servers.size()].port);
    for (std::size_t k = next++; k < options.sessions && !failed; k = next++) {
      const std::string body =
          nlohmann::json{{"user", "load"}, {"candidates", options.candidates}, {"seed", options.seed + k}}.dump();
      const auto answer = client->Post("/api/sessions", body, "application/json");
      const nlohmann::json doc =
          answer ? nlohmann::json::parse(answer->body, nullptr, false) : nlohmann::json(nlohmann::json::value_t::discarded);
      if (!answer || answer->status != 201 || doc.is_discarded()) {
        const std::lock_guard<std::mutex> lock(mutex);
        failure = answer ? std::to_string(answer->status) + " " + answer->body : "no answer";
        failed = true;
        return;
      }
      sessions.ids[k] = doc["id"].get<std::string>();
      const auto ranking = client->Get("/api/sessions/" + sessions.ids[k] + "/tasks/0/ranking");
      const nlohmann::json ranked = ranking ? nlohmann::json::parse(ranking->body, nullptr, false) : nlohmann::json();
      if (!ranking || ranking->status != 200 || ranked.is_discarded()) {
        const std::lock_guard<std::mutex> lock(mutex);
        failure = "reading a new session's ranking failed";
        failed = true;
        return;
      }
      sessions.last_ranked[k] = ranked["ranking"].back()["id"].get<std::string>();
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t c = 0; c < 4; ++c) threads.emplace_back(work, c);
  for (std::thread& t : threads) t.join();
  if (failed) throw std::runtime_error("bench load: creating a session failed: " + failure);
}

/// Every server reads every session once (GET its ranking), so that the timed phases see
/// servers that have loaded the sessions, as long-running ones have.
void warm_up(const Sessions& sessions, const std::vector<ServerProcess>& servers) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  auto work = [&] {
    std::vector<std::unique_ptr<httplib::Client>> clients;
    for (const ServerProcess& server : servers) clients.push_back(client_for(server.port));
    for (std::size_t k = next++; k < sessions.ids.size() * servers.size() && !failed; k = next++) {
      const auto answer = clients[k % servers.size()]->Get("/api/sessions/" + sessions.ids[k / servers.size()] + "/tasks/0/ranking");
      if (!answer || answer->status != 200) failed = true;
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t c = 0; c < 4; ++c) threads.emplace_back(work);
  for (std::thread& t : threads) t.join();
  if (failed) throw std::runtime_error("bench load: a server could not read a session while warming up");
}

nlohmann::json phase_json(const Phase& phase) {
  nlohmann::json statuses = nlohmann::json::object();
  std::size_t errors = 0;
  for (const auto& [status, count] : phase.statuses) {
    statuses[std::to_string(status)] = count;
    if (status != 200 && status != 422) errors += count;
  }
  std::size_t answered = 0;
  for (const auto& [status, count] : phase.statuses) answered += count;
  return {{"requests", answered},
          {"seconds", phase.seconds},
          {"requests_per_second", phase.seconds > 0 ? static_cast<double>(answered) / phase.seconds : 0.0},
          {"p50_ms", 1e3 * percentile(phase.latency, 0.50)},
          {"p90_ms", 1e3 * percentile(phase.latency, 0.90)},
          {"p99_ms", 1e3 * percentile(phase.latency, 0.99)},
          {"max_ms", 1e3 * percentile(phase.latency, 1.0)},
          {"statuses", statuses},
          {"resent_after_kill", phase.resent},
          {"errors", errors}};
}

void print_phase(const std::string& what, const nlohmann::json& p) {
  std::cout << std::left << std::setw(30) << what << std::right << std::fixed << std::setprecision(2) << p["requests"].get<std::size_t>()
            << " requests in " << p["seconds"].get<double>() << " s (" << std::setprecision(0)
            << p["requests_per_second"].get<double>() << "/s); feedback to ranking p50 " << std::setprecision(2)
            << p["p50_ms"].get<double>() << " ms, p90 " << p["p90_ms"].get<double>() << " ms, p99 " << p["p99_ms"].get<double>()
            << " ms, max " << p["max_ms"].get<double>() << " ms; errors " << p["errors"].get<std::size_t>() << " "
            << p["statuses"].dump() << "\n";
}

/// Every acknowledged re-rank event of each session is in the store (a kill may add events that
/// were stored but not answered, never lose answered ones).
nlohmann::json check_store(const std::string& db, const Sessions& sessions) {
  std::unique_ptr<Store> store = open_store(db, StoreOptions{});
  std::size_t lost = 0, stored_total = 0, acknowledged_total = 0;
  for (std::size_t k = 0; k < sessions.ids.size(); ++k) {
    std::size_t stored = 0;
    for (const EventRecord& event : store->events(sessions.ids[k]))
      if (event.kind == "rerank") ++stored;
    stored_total += stored;
    acknowledged_total += sessions.acknowledged[k];
    if (stored < sessions.acknowledged[k]) lost += sessions.acknowledged[k] - stored;
  }
  return {{"acknowledged", acknowledged_total}, {"stored", stored_total}, {"lost", lost}};
}

}  // namespace

CLI::App* add_bench_load_command(CLI::App& bench, BenchLoadOptions& options) {
  CLI::App* load = bench.add_subcommand(
      "load", "A crowd of HTTP clients sending feedback to coactive serve processes: requests/s, p50/p99, errors");
  load->add_option("--sessions", options.sessions, "Sessions created first")->check(CLI::Range(1, 100000))->capture_default_str();
  load->add_option("--clients", options.clients, "Clients sending feedback at once")->check(CLI::Range(1, 2000))->capture_default_str();
  load->add_option("--requests", options.requests, "Re-rank requests the crowd sends")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  load->add_option("--candidates", options.candidates, "Candidates per session")->check(CLI::Range(2, 200))->capture_default_str();
  load->add_option("--processes", options.processes, "Server processes (more than one needs a PostgreSQL --db)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  load->add_option("--db", options.db, "A PostgreSQL database (postgresql://...) instead of a scratch SQLite file");
  load->add_option("--synchronous", options.synchronous, "Store durability of the servers: full or normal")
      ->check(CLI::IsMember({"full", "normal"}))
      ->capture_default_str();
  load->add_option("--kill-after", options.kill_after,
                   "Kill the first server (SIGKILL) after this many of the crowd's requests (0: never)")
      ->capture_default_str();
  load->add_option("--think", options.think,
                   "Seconds a client waits between its requests (uniform in 0.5 to 1.5 times it; 0: at once)")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  load->add_option("--seed", options.seed, "Seed of the sessions and of the clients' choices")->capture_default_str();
  return load;
}

int run_bench_load(const BenchLoadOptions& options, const CommonOptions& common) {
  if (options.sessions == 0) throw InputError("", "--sessions", "at least one session");
  if (options.clients == 0) throw InputError("", "--clients", "at least one client");
  if (options.processes == 0) throw InputError("", "--processes", "at least one server process");
  const bool postgres = !options.db.empty() && is_postgres_uri(options.db);
  if (!options.db.empty() && !postgres) throw InputError("", "--db", "expected a postgresql:// location (default: a scratch SQLite file)");
  if (options.processes > 1 && !postgres)
    throw InputError("", "--processes", "several server processes share a PostgreSQL database (--db postgresql://...); "
                                        "a SQLite file is held by one server");
  if (options.kill_after > 0 && options.processes < 2)
    throw InputError("", "--kill-after", "killing a server needs another to carry on (--processes 2 or more)");
  const ScratchDirectory scratch("coactive-bench-load-");
  const std::string db = postgres ? options.db : (scratch.path() / "load.db").string();
  std::vector<ServerProcess> servers(options.processes);
  struct StopAll {
    std::vector<ServerProcess>& servers;
    ~StopAll() {
      for (ServerProcess& s : servers) stop_server(s, SIGTERM);
    }
  } stop_all{servers};
  for (std::size_t p = 0; p < options.processes; ++p) start_server(servers[p], db, options, scratch.path() / "serve.log");

  Sessions sessions;
  const auto created = Clock::now();
  create_sessions(sessions, servers, options);
  const double creating = seconds_since(created);
  const auto warming = Clock::now();
  warm_up(sessions, servers);
  const double warm = seconds_since(warming);

  // Reference: one client alone, then the crowd.
  const std::size_t alone_requests = std::min<std::size_t>(options.requests, 200);
  const Phase alone = run_phase(sessions, servers, 1, alone_requests, derive_seed(options.seed, 1), 0, 0.0);
  const Phase crowd = run_phase(sessions, servers, options.clients, options.requests, derive_seed(options.seed, 2),
                                options.kill_after, options.think);
  for (ServerProcess& s : servers) stop_server(s, SIGTERM);
  const nlohmann::json check = check_store(db, sessions);
  if (postgres) {
    std::unique_ptr<Store> store = open_store(db, StoreOptions{});
    for (const std::string& id : sessions.ids) store->delete_session(id);
  }

  const nlohmann::json alone_json = phase_json(alone), crowd_json = phase_json(crowd);
  const double ratio = alone_json["p50_ms"].get<double>() > 0
                           ? crowd_json["p99_ms"].get<double>() / alone_json["p50_ms"].get<double>()
                           : 0.0;
  const nlohmann::json out = {{"store", postgres ? uri_without_password(options.db) : "sqlite (scratch file)"},
                              {"processes", options.processes},
                              {"sessions", options.sessions},
                              {"candidates", options.candidates},
                              {"clients", options.clients},
                              {"think_seconds", options.think},
                              {"synchronous", options.synchronous},
                              {"creating_sessions_seconds", creating},
                              {"warm_up_seconds", warm},
                              {"alone", alone_json},
                              {"crowd", crowd_json},
                              {"crowd_p99_over_alone_p50", ratio},
                              {"killed_after", options.kill_after},
                              {"store_check", check}};
  if (common.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << options.processes << " server process" << (options.processes > 1 ? "es" : "") << " on "
              << out["store"].get<std::string>() << ", " << options.sessions << " sessions of " << options.candidates
              << " candidates (created in " << std::fixed << std::setprecision(1) << creating
              << " s; every server read every session in " << warm << " s)\n";
    print_phase("1 client (reference)", alone_json);
    print_phase(std::to_string(options.clients) + " clients" + (options.think > 0 ? " (think " + [&] { std::ostringstream t; t << std::fixed << std::setprecision(2) << options.think; return t.str(); }() + " s)" : ""),
                crowd_json);
    std::cout << "crowd p99 / alone p50: " << std::setprecision(1) << ratio << "\n";
    if (options.kill_after > 0)
      std::cout << "server 1 killed (SIGKILL) after " << options.kill_after << " requests; "
                << crowd_json["resent_after_kill"] << " in flight to it sent again to another\n";
    std::cout << "store: " << check["acknowledged"] << " acknowledged re-rank events, " << check["stored"] << " stored, "
              << check["lost"] << " lost\n";
  }
  return check["lost"].get<std::size_t>() == 0 ? 0 : 1;
}

}  // namespace coactive::cli
