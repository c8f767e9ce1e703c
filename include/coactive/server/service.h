#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/store/store.h"

namespace coactive {

/// Options of the coactive server (docs/api.md).
struct ServiceOptions {
  std::size_t candidates = 60;        ///< candidates per task when a session does not say
  std::size_t max_candidates = 200;   ///< largest candidate count a session may ask for
  std::size_t max_tasks = 50;         ///< largest number of tasks of one session
  std::size_t max_sessions = 10000;   ///< sessions the server holds (429 beyond: delete some)
  std::size_t max_session_candidates = 2000;  ///< tasks times candidates of one session (413 beyond)
  std::size_t max_corrections_per_task = 50;  ///< waypoint corrections kept per task (429 beyond)
  std::size_t max_events_per_session = 5000;  ///< feedback events of one session (429 beyond)
  /// A session's model is stored after every this many events (and at its start): the event
  /// log is the record, the model versions are checkpoints of its replay (docs/api.md, store).
  std::size_t model_snapshot_interval = 100;
  /// Rebuild every stored session when the server starts (a session that cannot be rebuilt is
  /// then known at once: unavailable_sessions()), instead of each on its first request.
  bool rebuild_sessions_at_start = false;
  /// Sessions kept rebuilt in memory: beyond, the one used least recently that no request
  /// holds leaves memory (its records stay) and is rebuilt on its next request.
  std::size_t max_loaded_sessions = 1000;
  std::size_t threads = 0;            ///< sampling and feature threads (0: all cores)
  std::uint64_t suite_seed = 1;       ///< seed of the generated suites whose tasks sessions pick
  std::vector<std::filesystem::path> package_paths;  ///< where package:// meshes are found
  /// The directories whose files (URDF, SRDF, meshes, MoveIt .scene files) a scene posted to
  /// the server may name; empty: none (built-in robots, built-in scenes and primitive shapes
  /// only). Sessions created by the operator (create_session with SceneFiles::kAny) and
  /// restored ones are not confined.
  std::vector<std::filesystem::path> scene_directories;
};

/// Which files the scenes of a new session may name.
enum class SceneFiles {
  kConfined,  ///< only those under ServiceOptions::scene_directories (a request's scenes)
  kAny,       ///< any (the operator's own, e.g. `serve --scene FILE`)
};

/// An error answered to the client: an HTTP status, a message and the offending field.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string message, std::string field = "");
  int status() const { return status_; }
  const std::string& field() const { return field_; }

 private:
  int status_;
  std::string field_;
};

/// The answer to one API request: a JSON body, or (for files and exports) raw bytes.
struct ApiResponse {
  int status = 200;
  nlohmann::json body;
  std::string raw;  ///< sent instead of the JSON body when `content_type` is not JSON
  std::string content_type = "application/json";
  std::map<std::string, std::string> headers;
};

/// The JSON error body of docs/api.md: {"error": {"status", "message", "field"}}.
ApiResponse error_response(int status, const std::string& message, const std::string& field = "");

/// The coactive server's logic, independent of HTTP: sessions of a user teaching the robot by
/// re-rank and waypoint feedback on the ranked candidates of each task, a TPP learner per
/// session, user-study records. Every change is committed to the store before it is answered;
/// on construction every stored session is rebuilt from the store (candidate sets and event
/// log), so a restarted server resumes where it stopped. Thread-safe.
class Service {
 public:
  Service(Store& store, ServiceOptions options = {});
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// Routes one request of the JSON API (docs/api.md). `path` starts with "/api"; `query`
  /// holds the URL's query parameters. Never throws: errors become error responses (500 for
  /// bugs).
  ApiResponse handle(const std::string& method, const std::string& path, const std::string& body,
                     const std::map<std::string, std::string>& query = {});

  /// Creates a session from a request body (docs/api.md, POST /api/sessions): its id and its
  /// participant key are random (128 bits each, from the system's entropy).
  /// @throws ApiError or InputError for bad requests
  nlohmann::json create_session(const nlohmann::json& request, SceneFiles files = SceneFiles::kConfined);

  /// Everything stored of a session, as one JSON document (docs/api.md, archive): its record,
  /// candidate sets, events, model versions, study records and cross scores.
  /// @throws ApiError 404 for an unknown session
  nlohmann::json archive(const std::string& session) const;
  /// Deletes a session from the store and the server (after its archive, if it is to be kept).
  /// @throws ApiError 404 for an unknown session
  void remove(const std::string& session);

  /// The session whose participant key is `key`, if any (compared in a time that does not
  /// depend on where the keys differ).
  std::optional<std::string> session_of_participant_key(const std::string& key);

  /// The model rebuilt from the session's stored event log alone, and whether it equals both
  /// the session's live model and the model version stored last, replayed up to its event
  /// (bit for bit).
  /// @throws ApiError 404 for an unknown session
  nlohmann::json replay(const std::string& session);

  /// Stored sessions, those that could not be restored included.
  std::size_t session_count() const;
  /// Sessions rebuilt in memory. A server starts without rebuilding the stored sessions: each
  /// is rebuilt on its first request, listed until then from its record and the state its last
  /// event recorded.
  std::size_t loaded_session_count() const;
  /// Stored sessions that could not be rebuilt at startup (a scene's mesh or URDF no longer
  /// found, ...): id -> why. Their records are kept; requests to them are answered 503.
  std::map<std::string, std::string> unavailable_sessions() const;
  Store& store() { return store_; }

 private:
  struct Session;
  struct SessionRequest;  // one request to a session's routes (session_request.h)
  /// The session in memory; on a shared store one another process created is loaded first.
  /// @throws ApiError 404 (no such session) or 503 (stored but cannot be rebuilt)
  std::shared_ptr<Session> find(const std::string& id);
  /// On a shared store (Store::shared, several server processes): the session as the store
  /// has it now, the events another process appended since this one read it applied to it;
  /// 404 when another process deleted it. The session itself otherwise.
  std::shared_ptr<Session> current(std::shared_ptr<Session> session);
  /// On a shared store: loads the sessions other processes created and drops those they
  /// deleted, keeping the store's order of creation. Nothing otherwise. One call at a time
  /// (others wait for it rather than rebuild the same sessions again).
  void sync_from_store();
  /// On a shared store: the one session `id` another process created, loaded from the store
  /// (false when the store has no such session).
  bool load_from_store(const std::string& id);
  /// A stored session not rebuilt yet, rebuilt now and served from then on (null when `id` is
  /// not such a session, or it cannot be rebuilt: it is then unavailable).
  std::shared_ptr<Session> wake(const std::string& id);
  /// Rebuilds `record` (outside the lock: other sessions keep being served meanwhile) and
  /// serves it, or keeps it unavailable when it cannot be rebuilt, if `claim()` (run under
  /// mutex_) agrees; the session another request put in memory meanwhile, if any; else null.
  std::shared_ptr<Session> rebuild_and_serve(const SessionRecord& record, const std::function<bool()>& claim);
  /// Keeps `record` as a session to rebuild on its first request when its last event (if any)
  /// recorded the state after it; false otherwise (a store written before events recorded
  /// it: the caller rebuilds the session). mutex_ held.
  bool keep_dormant(const SessionRecord& record, const EventRecord* last);
  /// While more than max_loaded_sessions are in memory, the least recently used one no
  /// request holds goes back to the store alone (dormant). mutex_ held.
  void evict_idle();
  /// The last step of create_session: an id and a participant key for the session, its spec
  /// completed, the session stored and served.
  nlohmann::json store_new_session(const std::shared_ptr<Session>& session, nlohmann::json spec,
                                   std::vector<nlohmann::json> candidate_docs, double created);
  /// replay() given the live model (its session's lock is held by the caller).
  nlohmann::json replay(const std::string& id, const nlohmann::json& live_model) const;
  ApiResponse route(const std::string& method, const std::vector<std::string>& parts, const nlohmann::json& body,
                    const std::map<std::string, std::string>& query);
  /// GET /api/sessions: every session, those that could not be restored listed from their records.
  nlohmann::json session_list();
  /// The routes of one session (session_routes.cpp), its lock held.
  ApiResponse session_route(const std::string& method, const std::vector<std::string>& parts, const nlohmann::json& body,
                            const std::map<std::string, std::string>& query, Session& session);
  /// The user-study routes (study_routes.cpp).
  ApiResponse study_route(const std::string& method, const std::vector<std::string>& parts);
  /// The session rebuilt from its stored candidates and events (those up to `up_to_seq` only,
  /// when given).
  std::shared_ptr<Session> rebuild(const SessionRecord& record, std::optional<std::int64_t> up_to_seq = std::nullopt) const;

  Store& store_;
  ServiceOptions options_;
  mutable std::mutex mutex_;
  std::mutex sync_mutex_;  ///< held by sync_from_store
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  /// Sessions that could not be rebuilt: their records and why.
  std::map<std::string, std::pair<SessionRecord, std::string>> unavailable_;
  /// Stored sessions not rebuilt yet: their records and what the list shows of them (the
  /// "after" of their last event: events, current_task, model_version).
  struct Dormant {
    SessionRecord record;
    nlohmann::json after;
  };
  std::map<std::string, Dormant> dormant_;
  std::uint64_t use_clock_ = 0;  ///< counts find()s: a session's last use (under mutex_)
  std::vector<std::string> order_;  ///< session ids in creation order (unavailable and dormant ones included)
};

/// `bytes` random bytes from the system's entropy (getrandom), as lowercase hex.
std::string random_hex(std::size_t bytes);

/// The maximum request body accepted by the server, in bytes (413 above it).
inline constexpr std::size_t kMaxRequestBytes = 1 << 20;

}  // namespace coactive
