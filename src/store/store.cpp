#include "coactive/store/store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

namespace coactive {
namespace {

const char* const kSchema = R"sql(
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS sessions (
  id TEXT PRIMARY KEY, user TEXT NOT NULL, created REAL NOT NULL, spec TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS candidates (
  session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL, created REAL NOT NULL,
  trajectories TEXT NOT NULL, PRIMARY KEY (session, task));
CREATE TABLE IF NOT EXISTS events (
  seq INTEGER PRIMARY KEY AUTOINCREMENT, session TEXT NOT NULL REFERENCES sessions(id),
  task INTEGER NOT NULL, kind TEXT NOT NULL, ranking TEXT NOT NULL, top TEXT NOT NULL,
  chosen TEXT NOT NULL, data TEXT NOT NULL, created REAL NOT NULL);
CREATE INDEX IF NOT EXISTS events_session ON events(session, seq);
CREATE TABLE IF NOT EXISTS models (
  session TEXT NOT NULL REFERENCES sessions(id), seq INTEGER NOT NULL, version INTEGER NOT NULL,
  model TEXT NOT NULL, created REAL NOT NULL, PRIMARY KEY (session, seq));
CREATE TABLE IF NOT EXISTS study (
  session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL, user TEXT NOT NULL,
  scene TEXT NOT NULL, reranks INTEGER NOT NULL, waypoints INTEGER NOT NULL, seconds REAL NOT NULL,
  self_score INTEGER NOT NULL, top TEXT NOT NULL, PRIMARY KEY (session, task));
CREATE TABLE IF NOT EXISTS cross_scores (
  id INTEGER PRIMARY KEY AUTOINCREMENT, session TEXT NOT NULL REFERENCES sessions(id),
  task INTEGER NOT NULL, rater TEXT NOT NULL, score INTEGER NOT NULL, created REAL NOT NULL);
)sql";

/// A prepared statement, reset after each use.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("store: preparing a statement failed: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& text) {
    check(sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(int i, std::int64_t value) {
    check(sqlite3_bind_int64(stmt_, i, value));
    return *this;
  }
  Statement& bind(int i, int value) { return bind(i, static_cast<std::int64_t>(value)); }
  Statement& bind(int i, double value) {
    check(sqlite3_bind_double(stmt_, i, value));
    return *this;
  }
  /// Runs a statement that returns no rows.
  void run() {
    const int rc = sqlite3_step(stmt_);
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("store: a write failed: ") + sqlite3_errmsg(db_));
  }
  /// Steps to the next row; false (and reset) at the end.
  bool next() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("store: a read failed: ") + sqlite3_errmsg(db_));
    return false;
  }
  std::string text(int column) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string();
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  nlohmann::json json(int column) const { return nlohmann::json::parse(text(column)); }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK) throw std::runtime_error(std::string("store: binding failed: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw std::runtime_error("store: " + message + " (in: " + sql.substr(0, 60) + ")");
  }
}

std::string dump(const nlohmann::json& value) { return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

}  // namespace

double unix_time() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct SqliteStore::Impl {
  std::filesystem::path path;
  sqlite3* db = nullptr;
  int lock_fd = -1;  // "<path>.lock", held with flock while the Store lives
  mutable std::mutex mutex;
  mutable std::map<std::string, std::unique_ptr<Statement>> statements;

  ~Impl() {
    statements.clear();
    if (db) sqlite3_close(db);
    if (lock_fd >= 0) close(lock_fd);  // releases the lock
  }

  /// Takes the exclusive lock of the database, or says who holds it.
  void lock() {
    const std::string lock_path = path.string() + ".lock";
    lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0)
      throw std::runtime_error(lock_path + ": cannot create the database's lock file: " + std::strerror(errno));
    if (flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char buffer[32] = {};
      const ssize_t n = pread(lock_fd, buffer, sizeof(buffer) - 1, 0);
      std::string holder = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      close(lock_fd);
      lock_fd = -1;
      if (error != EWOULDBLOCK) throw std::runtime_error(lock_path + ": cannot lock the database: " + std::strerror(error));
      throw StoreInUse(path.string() + ": the database is in use by another coactive server" +
                       (holder.empty() ? std::string() : " (process " + holder + ")") +
                       "; stop it, or give another database");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (ftruncate(lock_fd, 0) != 0 || pwrite(lock_fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
      throw std::runtime_error(lock_path + ": cannot write the database's lock file: " + std::strerror(errno));
  }
  Statement& statement(const char* sql) const {
    auto& slot = statements[sql];
    if (!slot) slot = std::make_unique<Statement>(db, sql);
    return *slot;
  }
  /// Runs `body` in one transaction, rolled back when it throws.
  template <typename F>
  void transaction(F&& body) {
    statement("BEGIN IMMEDIATE").run();
    try {
      body();
      statement("COMMIT").run();
    } catch (...) {
      try {
        statement("ROLLBACK").run();
      } catch (...) {
      }
      throw;
    }
  }
  void insert_candidates(const CandidateRecord& c) {
    statement("INSERT OR REPLACE INTO candidates (session, task, created, trajectories) VALUES (?, ?, ?, ?)")
        .bind(1, c.session).bind(2, c.task).bind(3, c.created).bind(4, dump(c.trajectories)).run();
  }
  void insert_model(const ModelRecord& m) {
    statement("INSERT OR REPLACE INTO models (session, seq, version, model, created) VALUES (?, ?, ?, ?, ?)")
        .bind(1, m.session).bind(2, m.seq).bind(3, m.version).bind(4, dump(m.model)).bind(5, m.created).run();
  }
};

SqliteStore::SqliteStore(const std::filesystem::path& path, const StoreOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  if (options.synchronous != "full" && options.synchronous != "normal")
    throw std::runtime_error("store: synchronous must be full or normal, got '" + options.synchronous + "'");
  if (options.exclusive && path != ":memory:") impl_->lock();
  if (sqlite3_open_v2(path.string().c_str(), &impl_->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string message = impl_->db ? sqlite3_errmsg(impl_->db) : "out of memory";
    throw std::runtime_error(path.string() + ": cannot open the database: " + message);
  }
  sqlite3_busy_timeout(impl_->db, 5000);
  exec(impl_->db, "PRAGMA journal_mode=WAL");
  exec(impl_->db, "PRAGMA synchronous=" + std::string(options.synchronous == "full" ? "FULL" : "NORMAL"));
  exec(impl_->db, "PRAGMA foreign_keys=ON");
  exec(impl_->db, std::string("BEGIN IMMEDIATE;") + kSchema);
  try {
    Statement version(impl_->db, "SELECT version FROM schema_version");
    if (version.next()) {
      const auto found = version.integer(0);
      while (version.next()) {
      }
      if (found != kStoreSchemaVersion)
        throw std::runtime_error(path.string() + ": schema version " + std::to_string(found) + ", this build reads " +
                                 std::to_string(kStoreSchemaVersion));
    } else {
      exec(impl_->db, "INSERT INTO schema_version (version) VALUES (" + std::to_string(kStoreSchemaVersion) + ")");
    }
    exec(impl_->db, "COMMIT");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

SqliteStore::~SqliteStore() = default;

const std::filesystem::path& SqliteStore::path() const { return impl_->path; }

void SqliteStore::create_session(const SessionRecord& session, const std::vector<CandidateRecord>& candidates,
                           const ModelRecord& model) {
  std::lock_guard lock(impl_->mutex);
  impl_->transaction([&] {
    impl_->statement("INSERT INTO sessions (id, user, created, spec) VALUES (?, ?, ?, ?)")
        .bind(1, session.id).bind(2, session.user).bind(3, session.created).bind(4, dump(session.spec)).run();
    for (const CandidateRecord& c : candidates) impl_->insert_candidates(c);
    impl_->insert_model(model);
  });
}

namespace {
SessionRecord read_session(const Statement& s) { return {s.text(0), s.text(1), s.real(2), s.json(3)}; }
}  // namespace

std::vector<SessionRecord> SqliteStore::sessions() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<SessionRecord> out;
  // Insertion order, which is the order of creation (ids are assigned and stored under one lock).
  auto& s = impl_->statement("SELECT id, user, created, spec FROM sessions ORDER BY rowid");
  while (s.next()) out.push_back(read_session(s));
  return out;
}

std::optional<SessionRecord> SqliteStore::session(const std::string& id) const {
  std::lock_guard lock(impl_->mutex);
  auto& s = impl_->statement("SELECT id, user, created, spec FROM sessions WHERE id = ?");
  s.bind(1, id);
  std::optional<SessionRecord> out;
  while (s.next()) out = read_session(s);
  return out;
}

std::vector<CandidateRecord> SqliteStore::candidates(const std::string& session) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<CandidateRecord> out;
  auto& s = impl_->statement("SELECT session, task, created, trajectories FROM candidates WHERE session = ? ORDER BY task");
  s.bind(1, session);
  while (s.next()) out.push_back({s.text(0), static_cast<int>(s.integer(1)), s.real(2), s.json(3)});
  return out;
}

std::int64_t SqliteStore::append_event(const EventRecord& event, const EventSideEffects& effects) {
  std::lock_guard lock(impl_->mutex);
  std::int64_t seq = 0;
  impl_->transaction([&] {
    if (effects.expected_last_seq) {
      auto& last = impl_->statement("SELECT COALESCE(MAX(seq), 0) FROM events WHERE session = ?");
      last.bind(1, event.session);
      std::int64_t found = 0;
      while (last.next()) found = last.integer(0);
      if (found != *effects.expected_last_seq)
        throw StoreConflict("session " + event.session + ": its last event is " + std::to_string(found) + ", not " +
                            std::to_string(*effects.expected_last_seq) + " (another writer appended first)");
    }
    impl_->statement("INSERT INTO events (session, task, kind, ranking, top, chosen, data, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
        .bind(1, event.session).bind(2, event.task).bind(3, event.kind).bind(4, dump(nlohmann::json(event.ranking)))
        .bind(5, event.top).bind(6, event.chosen).bind(7, dump(event.data)).bind(8, event.created).run();
    seq = sqlite3_last_insert_rowid(impl_->db);
    if (effects.model) {
      ModelRecord model = *effects.model;
      model.seq = seq;
      impl_->insert_model(model);
    }
    if (effects.remove_study_task) {
      impl_->statement("DELETE FROM study WHERE session = ? AND task = ?").bind(1, event.session).bind(2, *effects.remove_study_task).run();
      impl_->statement("DELETE FROM cross_scores WHERE session = ? AND task = ?")
          .bind(1, event.session)
          .bind(2, *effects.remove_study_task)
          .run();
    }
    if (effects.study) {
      const StudyRecord& r = *effects.study;
      impl_->statement("INSERT OR REPLACE INTO study (session, task, user, scene, reranks, waypoints, seconds, self_score, top) "
                       "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)")
          .bind(1, r.session).bind(2, r.task).bind(3, r.user).bind(4, r.scene).bind(5, r.reranks).bind(6, r.waypoints)
          .bind(7, r.seconds).bind(8, r.self_score).bind(9, r.top).run();
    }
  });
  return seq;
}

std::optional<std::int64_t> SqliteStore::last_event_seq(const std::string& session) const {
  std::lock_guard lock(impl_->mutex);
  auto& s = impl_->statement(
      "SELECT (SELECT COALESCE(MAX(seq), 0) FROM events WHERE session = ?1) FROM sessions WHERE id = ?1");
  s.bind(1, session);
  std::optional<std::int64_t> out;
  while (s.next()) out = s.integer(0);
  return out;
}

namespace {
template <typename Statement>
std::vector<EventRecord> read_events(Statement& s) {
  std::vector<EventRecord> out;
  while (s.next()) {
    EventRecord e;
    e.seq = s.integer(0);
    e.session = s.text(1);
    e.task = static_cast<int>(s.integer(2));
    e.kind = s.text(3);
    e.ranking = s.json(4).template get<std::vector<std::string>>();
    e.top = s.text(5);
    e.chosen = s.text(6);
    e.data = s.json(7);
    e.created = s.real(8);
    out.push_back(std::move(e));
  }
  return out;
}
}  // namespace

std::vector<EventRecord> SqliteStore::events(const std::string& session) const {
  std::lock_guard lock(impl_->mutex);
  auto& s = session.empty()
                ? impl_->statement("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events ORDER BY seq")
                : impl_->statement("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                                   "WHERE session = ? ORDER BY seq");
  if (!session.empty()) s.bind(1, session);
  return read_events(s);
}

std::vector<EventRecord> SqliteStore::events_after(const std::string& session, std::int64_t seq) const {
  std::lock_guard lock(impl_->mutex);
  auto& s = impl_->statement("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                             "WHERE session = ? AND seq > ? ORDER BY seq");
  s.bind(1, session).bind(2, seq);
  return read_events(s);
}

std::vector<EventRecord> SqliteStore::last_events() const {
  std::lock_guard lock(impl_->mutex);
  auto& s = impl_->statement("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                             "WHERE seq IN (SELECT MAX(seq) FROM events GROUP BY session) ORDER BY seq");
  return read_events(s);
}

std::vector<ModelRecord> SqliteStore::models(const std::string& session) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<ModelRecord> out;
  auto& s = impl_->statement("SELECT session, seq, version, model, created FROM models WHERE session = ? ORDER BY seq");
  s.bind(1, session);
  while (s.next()) out.push_back({s.text(0), s.integer(1), static_cast<int>(s.integer(2)), s.json(3), s.real(4)});
  return out;
}

std::optional<ModelRecord> SqliteStore::latest_model(const std::string& session) const {
  std::lock_guard lock(impl_->mutex);
  auto& s = impl_->statement(
      "SELECT session, seq, version, model, created FROM models WHERE session = ? ORDER BY seq DESC LIMIT 1");
  s.bind(1, session);
  std::optional<ModelRecord> out;
  while (s.next()) out = ModelRecord{s.text(0), s.integer(1), static_cast<int>(s.integer(2)), s.json(3), s.real(4)};
  return out;
}

std::vector<StudyRecord> SqliteStore::study_records() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<StudyRecord> out;
  auto& s = impl_->statement(
      "SELECT study.session, task, study.user, scene, reranks, waypoints, seconds, self_score, top FROM study "
      "JOIN sessions ON sessions.id = study.session ORDER BY study.user, sessions.created, study.session, task");
  while (s.next())
    out.push_back({s.text(0), static_cast<int>(s.integer(1)), s.text(2), s.text(3), static_cast<int>(s.integer(4)),
                   static_cast<int>(s.integer(5)), s.real(6), static_cast<int>(s.integer(7)), s.text(8)});
  return out;
}

void SqliteStore::add_cross_score(const CrossScoreRecord& score) {
  std::lock_guard lock(impl_->mutex);
  impl_->transaction([&] {
    impl_->statement("INSERT INTO cross_scores (session, task, rater, score, created) VALUES (?, ?, ?, ?, ?)")
        .bind(1, score.session).bind(2, score.task).bind(3, score.rater).bind(4, score.score).bind(5, score.created).run();
  });
}

std::vector<CrossScoreRecord> SqliteStore::cross_scores() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<CrossScoreRecord> out;
  auto& s = impl_->statement("SELECT session, task, rater, score, created FROM cross_scores ORDER BY id");
  while (s.next()) out.push_back({s.text(0), static_cast<int>(s.integer(1)), s.text(2), static_cast<int>(s.integer(3)), s.real(4)});
  return out;
}

bool SqliteStore::delete_session(const std::string& id) {
  std::lock_guard lock(impl_->mutex);
  bool found = false;
  impl_->transaction([&] {
    auto& exists = impl_->statement("SELECT 1 FROM sessions WHERE id = ?");
    exists.bind(1, id);
    found = exists.next();
    while (exists.next()) {
    }
    if (!found) return;
    // Children first (the foreign keys point to the session).
    impl_->statement("DELETE FROM cross_scores WHERE session = ?").bind(1, id).run();
    impl_->statement("DELETE FROM study WHERE session = ?").bind(1, id).run();
    impl_->statement("DELETE FROM models WHERE session = ?").bind(1, id).run();
    impl_->statement("DELETE FROM events WHERE session = ?").bind(1, id).run();
    impl_->statement("DELETE FROM candidates WHERE session = ?").bind(1, id).run();
    impl_->statement("DELETE FROM sessions WHERE id = ?").bind(1, id).run();
  });
  return found;
}

void check_store_table(const std::string& table) {
  static const char* const kTables[] = {"sessions", "candidates", "events", "models", "study", "cross_scores"};
  bool known = false;
  for (const char* t : kTables) known = known || table == t;
  if (!known) throw std::invalid_argument("store: no table " + table);
}

std::int64_t SqliteStore::count(const std::string& table) const {
  check_store_table(table);
  std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, ("SELECT COUNT(*) FROM " + table).c_str());
  std::int64_t n = 0;
  while (s.next()) n = s.integer(0);
  return n;
}

bool is_postgres_uri(const std::string& location) {
  return location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
}

}  // namespace coactive
