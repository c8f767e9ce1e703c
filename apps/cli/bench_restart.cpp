// `coactive bench restart`: how long a server takes to resume a store of many feedback events,
// against reading the same events alone from the store.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include <nlohmann/json.hpp>

#include "coactive/core/error.h"
#include "coactive/server/service.h"
#include "coactive/store/store.h"
#include "commands.h"

namespace coactive::cli {

ScratchDirectory::ScratchDirectory(const std::string& prefix)
    : path_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
  std::filesystem::create_directories(path_);
}

ScratchDirectory::~ScratchDirectory() {
  std::error_code error;
  std::filesystem::remove_all(path_, error);
}

int run_bench_restart(const BenchRestartOptions& options, const CommonOptions& common) {
  if (options.sessions == 0) throw InputError("", "--sessions", "at least one session");
  const ScratchDirectory scratch("coactive-bench-restart-");
  const std::filesystem::path& dir = scratch.path();
  const auto db = dir / "restart.db";
  ServiceOptions service_options;
  service_options.candidates = options.candidates;
  service_options.package_paths = common.package_paths;
  service_options.max_events_per_session = options.events + 1;
  StoreOptions store_options;
  store_options.synchronous = "normal";  // filling the store: its durability is not measured

  // Fill: `sessions` sessions of the default scene, then `events` re-rank events among them in
  // turn, each choosing the candidate ranked last.
  const auto fill_start = std::chrono::steady_clock::now();
  {
    SqliteStore store(db, store_options);
    Service service(store, service_options);
    std::vector<std::string> ids, last;
    for (std::size_t k = 0; k < options.sessions; ++k) {
      const ApiResponse created = service.handle(
          "POST", "/api/sessions",
          nlohmann::json{{"user", "bench"}, {"candidates", options.candidates}, {"seed", options.seed + k}}.dump());
      if (created.status != 201) throw std::runtime_error("bench restart: creating a session failed: " + created.body.dump());
      ids.push_back(created.body.at("id"));
      last.push_back(service.handle("GET", "/api/sessions/" + ids.back() + "/tasks/0/ranking", "")
                         .body.at("ranking").back().at("id"));
    }
    for (std::size_t i = 0; i < options.events; ++i) {
      const std::size_t k = i % ids.size();
      const ApiResponse r = service.handle("POST", "/api/sessions/" + ids[k] + "/tasks/0/rerank",
                                           nlohmann::json{{"chosen", last[k]}}.dump());
      if (r.status != 200) throw std::runtime_error("bench restart: feedback failed: " + r.body.dump());
      last[k] = r.body.at("ranking").back().at("id").get<std::string>();
    }
  }
  const double fill = seconds_since(fill_start);
  std::error_code error;
  std::uintmax_t bytes = std::filesystem::file_size(db, error);
  for (const char* suffix : {"-wal", "-shm"}) {
    const auto part = std::filesystem::path(db.string() + suffix);
    if (std::filesystem::exists(part, error)) bytes += std::filesystem::file_size(part, error);
  }

  // Restart: the store opened and the session list answered (the server serving), then every
  // session's first request (each rebuilt: candidate sets parsed and featurised, the event log
  // replayed); the reference reads the events alone.
  std::vector<double> restart, rebuilt, read_events;
  std::size_t restored = 0, events_read = 0;
  for (std::size_t r = 0; r < options.repeat; ++r) {
    auto start = std::chrono::steady_clock::now();
    {
      SqliteStore store(db, store_options);
      Service service(store, service_options);
      const ApiResponse list = service.handle("GET", "/api/sessions", "");
      if (list.status != 200) throw std::runtime_error("bench restart: the session list failed: " + list.body.dump());
      restart.push_back(seconds_since(start));
      restored = list.body.at("sessions").size();
      for (const auto& entry : list.body.at("sessions")) {
        const ApiResponse one = service.handle("GET", "/api/sessions/" + entry.at("id").get<std::string>(), "");
        if (one.status != 200) throw std::runtime_error("bench restart: a session failed: " + one.body.dump());
      }
      rebuilt.push_back(seconds_since(start));
    }
    start = std::chrono::steady_clock::now();
    {
      SqliteStore store(db, store_options);
      events_read = store.events("").size();
    }
    read_events.push_back(seconds_since(start));
  }
  auto best = [](std::vector<double> v) { return *std::min_element(v.begin(), v.end()); };
  const double restart_s = best(restart), rebuilt_s = best(rebuilt), read_s = best(read_events);
  if (common.json) {
    std::cout << nlohmann::json{{"sessions", restored},
                                {"events", events_read},
                                {"candidates", options.candidates},
                                {"store_bytes", bytes},
                                {"fill_seconds", fill},
                                {"restart_seconds", restart_s},
                                {"every_session_rebuilt_seconds", rebuilt_s},
                                {"read_events_seconds", read_s},
                                {"ratio", read_s > 0 ? restart_s / read_s : 0.0}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(3) << "store              " << restored << " sessions, " << events_read
              << " events, " << std::setprecision(1) << static_cast<double>(bytes) / 1e6 << " MB (filled in "
              << fill << " s)\n"
              << std::setprecision(3) << "restart            " << restart_s << " s (best of " << options.repeat
              << "): store opened, the session list answered\n"
              << "  every session's first request answered (each rebuilt) after " << rebuilt_s << " s\n"
              << "  reference: reading the events alone " << read_s << " s (ratio " << std::setprecision(2)
              << (read_s > 0 ? restart_s / read_s : 0.0) << ")\n";
  }
  return 0;
}

}  // namespace coactive::cli
