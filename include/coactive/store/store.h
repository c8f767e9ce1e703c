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
  /// The seq of the session's last event as the writer knows it (0: none): when another
  /// writer has appended since, nothing is written and append_event throws StoreConflict.
  std::optional<std::int64_t> expected_last_seq;
};

/// Durability of a commit: "full" syncs the write-ahead log on every commit (survives power
/// loss); "normal" survives a crash of the process but not of the machine.
struct StoreOptions {
  std::string synchronous = "full";
  /// Hold the database for this Store alone: an exclusive lock on "<path>.lock" (flock), taken
  /// before the database is opened and released when the Store is destroyed or its process
  /// ends, so that two servers never write one database. (SQLite only: a PostgreSQL store is
  /// shared by design.)
  bool exclusive = true;
};

/// Another Store holds the database (StoreOptions::exclusive): what() names the file and,
/// when known, the process that holds it.
class StoreInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An append whose EventSideEffects::expected_last_seq is no longer the session's last event:
/// another writer (another server process on a shared store) appended first.
class StoreConflict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The server's database: sessions, candidate sets, the append-only event log, model
/// checkpoints, user-study records and cross scores. Every append is one transaction,
/// committed before the call returns. Implementations are thread-safe.
class Store {
 public:
  virtual ~Store() = default;

  /// Where the data is: a file path, or a PostgreSQL connection URI without its password.
  virtual std::string location() const = 0;
  /// True when other processes may write the same data at the same time (PostgreSQL): a reader
  /// must then check that what it holds in memory is still the latest (last_event_seq).
  virtual bool shared() const = 0;

  /// Inserts a session, the candidate sets of its tasks and its initial model in one transaction.
  virtual void create_session(const SessionRecord& session, const std::vector<CandidateRecord>& candidates,
                              const ModelRecord& model) = 0;
  /// Every session, in the order of creation.
  virtual std::vector<SessionRecord> sessions() const = 0;
  virtual std::optional<SessionRecord> session(const std::string& id) const = 0;

  virtual std::vector<CandidateRecord> candidates(const std::string& session) const = 0;

  /// Appends an event and its side effects in one transaction; returns the event's seq (seqs
  /// increase across the whole store).
  /// @throws StoreConflict when effects.expected_last_seq is given and is not the session's last seq
  virtual std::int64_t append_event(const EventRecord& event, const EventSideEffects& effects = {}) = 0;
  /// The seq of a session's last event (0 when it has none); nothing when there is no such session.
  virtual std::optional<std::int64_t> last_event_seq(const std::string& session) const = 0;
  /// Events of a session in order (all sessions when `session` is empty).
  virtual std::vector<EventRecord> events(const std::string& session) const = 0;
  /// The events of a session after event `seq` (every one for 0), in order: what another
  /// process appended since this one last read the session.
  virtual std::vector<EventRecord> events_after(const std::string& session, std::int64_t seq) const = 0;
  /// The last event of every session that has events, in seq order: what a server lists of a
  /// session it has not rebuilt yet (its `data` "after").
  virtual std::vector<EventRecord> last_events() const = 0;
  virtual std::vector<ModelRecord> models(const std::string& session) const = 0;
  virtual std::optional<ModelRecord> latest_model(const std::string& session) const = 0;

  virtual std::vector<StudyRecord> study_records() const = 0;
  virtual void add_cross_score(const CrossScoreRecord& score) = 0;
  virtual std::vector<CrossScoreRecord> cross_scores() const = 0;

  /// Deletes a session and every row of it (candidates, events, models, study records, cross
  /// scores) in one transaction; false when there is no such session.
  virtual bool delete_session(const std::string& id) = 0;

  /// Number of rows of a table (sessions, candidates, events, models, study, cross_scores).
  /// @throws std::invalid_argument for another table
  virtual std::int64_t count(const std::string& table) const = 0;
};

/// The store in one SQLite file in WAL mode, held by one process at a time.
class SqliteStore : public Store {
 public:
  /// Opens or creates the database and its schema.
  /// @throws StoreInUse when another Store (in this or another process) holds the database
  /// @throws std::runtime_error when the file cannot be opened or has another schema version
  explicit SqliteStore(const std::filesystem::path& path, const StoreOptions& options = {});
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  const std::filesystem::path& path() const;
  std::string location() const override { return path().string(); }
  bool shared() const override { return false; }

  void create_session(const SessionRecord& session, const std::vector<CandidateRecord>& candidates,
                      const ModelRecord& model) override;
  std::vector<SessionRecord> sessions() const override;
  std::optional<SessionRecord> session(const std::string& id) const override;
  std::vector<CandidateRecord> candidates(const std::string& session) const override;
  std::int64_t append_event(const EventRecord& event, const EventSideEffects& effects = {}) override;
  std::optional<std::int64_t> last_event_seq(const std::string& session) const override;
  std::vector<EventRecord> events(const std::string& session) const override;
  std::vector<EventRecord> events_after(const std::string& session, std::int64_t seq) const override;
  std::vector<EventRecord> last_events() const override;
  std::vector<ModelRecord> models(const std::string& session) const override;
  std::optional<ModelRecord> latest_model(const std::string& session) const override;
  std::vector<StudyRecord> study_records() const override;
  void add_cross_score(const CrossScoreRecord& score) override;
  std::vector<CrossScoreRecord> cross_scores() const override;
  bool delete_session(const std::string& id) override;
  std::int64_t count(const std::string& table) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks a table name for Store::count.
/// @throws std::invalid_argument for a name that is not one of the store's tables
void check_store_table(const std::string& table);

/// True for a PostgreSQL connection URI (postgresql://... or postgres://...).
bool is_postgres_uri(const std::string& location);

/// Opens the store at `location`: a PostgreSQL connection URI (coactive/store/postgres_store.h)
/// or a SQLite file path.
std::unique_ptr<Store> open_store(const std::string& location, const StoreOptions& options = {});

/// Seconds since the Unix epoch, for record timestamps.
double unix_time();

}  // namespace coactive
