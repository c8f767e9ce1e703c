#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace coactive {

/// Version of the store's schema (table schema_version); docs/api.md describes it.
inline constexpr int kStoreSchemaVersion = 1;

/// A session as stored: its id, user, creation time and the specification the server rebuilds
/// it from (seed, candidate count, the scenes of its tasks, the feature scaling).
struct SessionRecord {
  std::string id;
  std::string user;
  double created = 0.0;  ///< s since the Unix epoch
  nlohmann::json spec = nlohmann::json::object();
};

/// The candidate set sampled for one task of a session.
struct CandidateRecord {
  std::string session;
  int task = 0;
  double created = 0.0;
  nlohmann::json trajectories = nlohmann::json::array();  ///< the trajectory-set document
};

/// One feedback event: everything needed to replay it.
struct EventRecord {
  std::int64_t seq = 0;  ///< assigned by the store, increasing over the whole database
  std::string session;
  int task = 0;
  std::string kind;  ///< "rerank", "waypoint", "satisfied" or "undo"
  std::vector<std::string> ranking;  ///< ids as presented (best first) when the event was given
  std::string top;                   ///< the presented top id
  std::string chosen;                ///< rerank: the preferred id; waypoint: the new trajectory's id
  nlohmann::json data = nlohmann::json::object();  ///< kind-specific (corrected trajectory, score, undone seq)
  double created = 0.0;
};

/// A model version: the TPP weights after event `seq` (0: the initial model).
struct ModelRecord {
  std::string session;
  std::int64_t seq = 0;
  int version = 0;  ///< number of effective feedback updates
  nlohmann::json model = nlohmann::json::object();
  double created = 0.0;
};

/// A user-study record of one satisfied task.
struct StudyRecord {
  std::string session;
  int task = 0;
  std::string user;
  std::string scene;
  int reranks = 0;
  int waypoints = 0;
  double seconds = 0.0;  ///< from the task's presentation to its satisfaction
  int self_score = 0;    ///< 1..5
  std::string top;       ///< the learned trajectory the user was satisfied with
};

/// A cross score: `rater` rated the learned trajectory of another user's task.
struct CrossScoreRecord {
  std::string session;
  int task = 0;
  std::string rater;
  int score = 0;  ///< 1..5
  double created = 0.0;
};

/// Changes committed in the same transaction as an appended event.
struct EventSideEffects {
  std::optional<ModelRecord> model;             ///< the model after the event
  std::optional<StudyRecord> study;             ///< inserted or replaced
  /// The study record and the cross scores of this task of the session deleted (a satisfaction undone)
  std::optional<int> remove_study_task;
};

/// Durability of a commit: "full" syncs the write-ahead log on every commit (survives power
/// loss); "normal" survives a crash of the process but not of the machine.
struct StoreOptions {
  std::string synchronous = "full";
  /// Hold the database for this Store alone: an exclusive lock on "<path>.lock" (flock), taken
  /// before the database is opened and released when the Store is destroyed or its process
  /// ends, so that two servers never write one database.
  bool exclusive = true;
};

/// Another Store holds the database (StoreOptions::exclusive): what() names the file and,
/// when known, the process that holds it.
class StoreInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The server's database: one SQLite file in WAL mode holding sessions, candidate sets, the
/// append-only event log, every model version, user-study records and cross scores. Every
/// append is one transaction, committed before the call returns. Thread-safe (one internal
/// lock).
class Store {
 public:
  /// Opens or creates the database and its schema.
  /// @throws StoreInUse when another Store (in this or another process) holds the database
  /// @throws std::runtime_error when the file cannot be opened or has another schema version
  explicit Store(const std::filesystem::path& path, const StoreOptions& options = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::filesystem::path& path() const;

  /// Inserts a session, the candidate sets of its tasks and its initial model in one transaction.
  void create_session(const SessionRecord& session, const std::vector<CandidateRecord>& candidates,
                      const ModelRecord& model);
  std::vector<SessionRecord> sessions() const;
  std::optional<SessionRecord> session(const std::string& id) const;

  std::vector<CandidateRecord> candidates(const std::string& session) const;

  /// Appends an event and its side effects in one transaction; returns the event's seq.
  std::int64_t append_event(const EventRecord& event, const EventSideEffects& effects = {});
  /// Events of a session in order (all sessions when `session` is empty).
  std::vector<EventRecord> events(const std::string& session) const;
  std::vector<ModelRecord> models(const std::string& session) const;
  std::optional<ModelRecord> latest_model(const std::string& session) const;

  std::vector<StudyRecord> study_records() const;
  void add_cross_score(const CrossScoreRecord& score);
  std::vector<CrossScoreRecord> cross_scores() const;

  /// Deletes a session and every row of it (candidates, events, models, study records, cross
  /// scores) in one transaction; false when there is no such session.
  bool delete_session(const std::string& id);

  /// Number of rows of a table (for tests and diagnostics).
  std::int64_t count(const std::string& table) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Seconds since the Unix epoch, for record timestamps.
double unix_time();

}  // namespace coactive
