// The store in PostgreSQL (libpqxx), and open_store, which picks SQLite or PostgreSQL by the
// location's form.
#include "coactive/store/postgres_store.h"

#include <cstdio>
#include <mutex>
#include <stdexcept>

#include <pqxx/pqxx>

namespace coactive {
namespace {

const char* const kSchema = R"sql(
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS sessions (
  ord BIGSERIAL NOT NULL, id TEXT PRIMARY KEY, "user" TEXT NOT NULL, created DOUBLE PRECISION NOT NULL,
  spec TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS candidates (
  session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL, created DOUBLE PRECISION NOT NULL,
  trajectories TEXT NOT NULL, PRIMARY KEY (session, task));
CREATE TABLE IF NOT EXISTS events (
  seq BIGSERIAL PRIMARY KEY, session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL,
  kind TEXT NOT NULL, ranking TEXT NOT NULL, top TEXT NOT NULL, chosen TEXT NOT NULL, data TEXT NOT NULL,
  created DOUBLE PRECISION NOT NULL);
CREATE INDEX IF NOT EXISTS events_session ON events(session, seq);
CREATE TABLE IF NOT EXISTS models (
  session TEXT NOT NULL REFERENCES sessions(id), seq BIGINT NOT NULL, version INTEGER NOT NULL,
  model TEXT NOT NULL, created DOUBLE PRECISION NOT NULL, PRIMARY KEY (session, seq));
CREATE TABLE IF NOT EXISTS study (
  session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL, "user" TEXT NOT NULL,
  scene TEXT NOT NULL, reranks INTEGER NOT NULL, waypoints INTEGER NOT NULL, seconds DOUBLE PRECISION NOT NULL,
  self_score INTEGER NOT NULL, top TEXT NOT NULL, PRIMARY KEY (session, task));
CREATE TABLE IF NOT EXISTS cross_scores (
  id BIGSERIAL PRIMARY KEY, session TEXT NOT NULL REFERENCES sessions(id), task INTEGER NOT NULL,
  rater TEXT NOT NULL, score INTEGER NOT NULL, created DOUBLE PRECISION NOT NULL);
)sql";

/// The advisory lock key under which the schema is created (any fixed number).
constexpr long kSchemaLock = 0x636f6163;

std::string dump(const nlohmann::json& value) { return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

/// A double as text that reads back to the same bits.
std::string exact(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::int64_t integer(const pqxx::field& f) { return f.as<long long>(); }
double real(const pqxx::field& f) { return f.as<double>(); }
std::string text(const pqxx::field& f) { return f.as<std::string>(); }
nlohmann::json json(const pqxx::field& f) { return nlohmann::json::parse(f.as<std::string>()); }

}  // namespace

std::string uri_without_password(const std::string& uri) {
  const auto scheme = uri.find("://");
  if (scheme == std::string::npos) return uri;
  const auto authority_end = uri.find_first_of("/?", scheme + 3);
  const auto at = uri.rfind('@', authority_end == std::string::npos ? std::string::npos : authority_end);
  if (at == std::string::npos || at < scheme) return uri;
  const auto colon = uri.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return uri;
  return uri.substr(0, colon) + uri.substr(at);
}

struct PostgresStore::Impl {
  std::string uri;
  std::string location;
  mutable std::mutex mutex;
  mutable std::unique_ptr<pqxx::connection> connection;

  /// The connection, opened again when it was lost.
  pqxx::connection& connected() const {
    if (!connection || !connection->is_open()) {
      try {
        connection = std::make_unique<pqxx::connection>(uri);
      } catch (const std::exception& e) {
        connection.reset();
        throw std::runtime_error(location + ": cannot connect to the database: " + e.what());
      }
    }
    return *connection;
  }

  /// Runs `body` with a transaction, committed when it returns and rolled back when it throws;
  /// database errors become std::runtime_error naming the location (StoreConflict passes as is).
  template <typename F>
  auto with_transaction(F&& body) const {
    std::lock_guard lock(mutex);
    try {
      pqxx::work txn(connected());
      if constexpr (std::is_void_v<decltype(body(txn))>) {
        body(txn);
        txn.commit();
      } else {
        auto out = body(txn);
        txn.commit();
        return out;
      }
    } catch (const StoreConflict&) {
      throw;
    } catch (const pqxx::broken_connection& e) {
      connection.reset();
      throw std::runtime_error(location + ": the connection to the database was lost: " + e.what());
    } catch (const pqxx::sql_error& e) {
      throw std::runtime_error(location + ": " + e.what());
    }
  }
};

PostgresStore::PostgresStore(const std::string& uri) : impl_(std::make_unique<Impl>()) {
  impl_->uri = uri;
  impl_->location = uri_without_password(uri);
  impl_->with_transaction([&](pqxx::work& txn) {
    txn.exec_params("SELECT pg_advisory_xact_lock($1)", kSchemaLock);
    txn.exec(kSchema);
    const pqxx::result version = txn.exec("SELECT version FROM schema_version");
    if (version.empty()) {
      txn.exec_params("INSERT INTO schema_version (version) VALUES ($1)", kStoreSchemaVersion);
    } else if (integer(version[0][0]) != kStoreSchemaVersion) {
      throw std::runtime_error(impl_->location + ": schema version " + text(version[0][0]) + ", this build reads " +
                               std::to_string(kStoreSchemaVersion));
    }
  });
}

PostgresStore::~PostgresStore() = default;

std::string PostgresStore::location() const { return impl_->location; }

namespace {

void insert_model(pqxx::work& txn, const ModelRecord& m) {
  txn.exec_params(
      "INSERT INTO models (session, seq, version, model, created) VALUES ($1, $2, $3, $4, $5::double precision) "
      "ON CONFLICT (session, seq) DO UPDATE SET version = EXCLUDED.version, model = EXCLUDED.model, created = EXCLUDED.created",
      m.session, static_cast<long long>(m.seq), m.version, dump(m.model), exact(m.created));
}

SessionRecord read_session(const pqxx::row& r) { return {text(r[0]), text(r[1]), real(r[2]), json(r[3])}; }

}  // namespace

void PostgresStore::create_session(const SessionRecord& session, const std::vector<CandidateRecord>& candidates,
                                   const ModelRecord& model) {
  impl_->with_transaction([&](pqxx::work& txn) {
    txn.exec_params("INSERT INTO sessions (id, \"user\", created, spec) VALUES ($1, $2, $3::double precision, $4)",
                    session.id, session.user, exact(session.created), dump(session.spec));
    for (const CandidateRecord& c : candidates)
      txn.exec_params("INSERT INTO candidates (session, task, created, trajectories) VALUES ($1, $2, $3::double precision, $4)",
                      c.session, c.task, exact(c.created), dump(c.trajectories));
    insert_model(txn, model);
  });
}

std::vector<SessionRecord> PostgresStore::sessions() const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::vector<SessionRecord> out;
    for (const pqxx::row& r : txn.exec("SELECT id, \"user\", created, spec FROM sessions ORDER BY ord"))
      out.push_back(read_session(r));
    return out;
  });
}

std::optional<SessionRecord> PostgresStore::session(const std::string& id) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::optional<SessionRecord> out;
    for (const pqxx::row& r : txn.exec_params("SELECT id, \"user\", created, spec FROM sessions WHERE id = $1", id))
      out = read_session(r);
    return out;
  });
}

std::vector<CandidateRecord> PostgresStore::candidates(const std::string& session) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::vector<CandidateRecord> out;
    for (const pqxx::row& r : txn.exec_params(
             "SELECT session, task, created, trajectories FROM candidates WHERE session = $1 ORDER BY task", session))
      out.push_back({text(r[0]), static_cast<int>(integer(r[1])), real(r[2]), json(r[3])});
    return out;
  });
}

std::int64_t PostgresStore::append_event(const EventRecord& event, const EventSideEffects& effects) {
  return impl_->with_transaction([&](pqxx::work& txn) {
    // The session's row lock orders every append to it, whichever process makes it.
    if (txn.exec_params("SELECT 1 FROM sessions WHERE id = $1 FOR UPDATE", event.session).empty())
      throw StoreConflict("session " + event.session + " is no longer in the store (another server process deleted it)");
    if (effects.expected_last_seq) {
      const std::int64_t found =
          integer(txn.exec_params("SELECT COALESCE(MAX(seq), 0) FROM events WHERE session = $1", event.session)[0][0]);
      if (found != *effects.expected_last_seq)
        throw StoreConflict("session " + event.session + ": its last event is " + std::to_string(found) + ", not " +
                            std::to_string(*effects.expected_last_seq) + " (another server process appended first)");
    }
    const std::int64_t seq = integer(
        txn.exec_params("INSERT INTO events (session, task, kind, ranking, top, chosen, data, created) "
                        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8::double precision) RETURNING seq",
                        event.session, event.task, event.kind, dump(nlohmann::json(event.ranking)), event.top, event.chosen,
                        dump(event.data), exact(event.created))[0][0]);
    if (effects.model) {
      ModelRecord model = *effects.model;
      model.seq = seq;
      insert_model(txn, model);
    }
    if (effects.remove_study_task) {
      txn.exec_params("DELETE FROM study WHERE session = $1 AND task = $2", event.session, *effects.remove_study_task);
      txn.exec_params("DELETE FROM cross_scores WHERE session = $1 AND task = $2", event.session, *effects.remove_study_task);
    }
    if (effects.study) {
      const StudyRecord& r = *effects.study;
      txn.exec_params(
          "INSERT INTO study (session, task, \"user\", scene, reranks, waypoints, seconds, self_score, top) "
          "VALUES ($1, $2, $3, $4, $5, $6, $7::double precision, $8, $9) ON CONFLICT (session, task) DO UPDATE SET "
          "\"user\" = EXCLUDED.\"user\", scene = EXCLUDED.scene, reranks = EXCLUDED.reranks, waypoints = EXCLUDED.waypoints, "
          "seconds = EXCLUDED.seconds, self_score = EXCLUDED.self_score, top = EXCLUDED.top",
          r.session, r.task, r.user, r.scene, r.reranks, r.waypoints, exact(r.seconds), r.self_score, r.top);
    }
    return seq;
  });
}

std::optional<std::int64_t> PostgresStore::last_event_seq(const std::string& session) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::optional<std::int64_t> out;
    for (const pqxx::row& r : txn.exec_params(
             "SELECT (SELECT COALESCE(MAX(seq), 0) FROM events WHERE session = $1) FROM sessions WHERE id = $1", session))
      out = integer(r[0]);
    return out;
  });
}

namespace {
std::vector<EventRecord> read_events(const pqxx::result& rows) {
  std::vector<EventRecord> out;
  for (const pqxx::row& r : rows) {
    EventRecord e;
    e.seq = integer(r[0]);
    e.session = text(r[1]);
    e.task = static_cast<int>(integer(r[2]));
    e.kind = text(r[3]);
    e.ranking = json(r[4]).get<std::vector<std::string>>();
    e.top = text(r[5]);
    e.chosen = text(r[6]);
    e.data = json(r[7]);
    e.created = real(r[8]);
    out.push_back(std::move(e));
  }
  return out;
}
}  // namespace

std::vector<EventRecord> PostgresStore::events(const std::string& session) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    return read_events(session.empty()
                           ? txn.exec("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events ORDER BY seq")
                           : txn.exec_params("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                                             "WHERE session = $1 ORDER BY seq",
                                             session));
  });
}

std::vector<EventRecord> PostgresStore::events_after(const std::string& session, std::int64_t seq) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    return read_events(txn.exec_params("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                                       "WHERE session = $1 AND seq > $2 ORDER BY seq",
                                       session, seq));
  });
}

std::vector<EventRecord> PostgresStore::last_events() const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    return read_events(txn.exec("SELECT seq, session, task, kind, ranking, top, chosen, data, created FROM events "
                                "WHERE seq IN (SELECT MAX(seq) FROM events GROUP BY session) ORDER BY seq"));
  });
}

std::vector<ModelRecord> PostgresStore::models(const std::string& session) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::vector<ModelRecord> out;
    for (const pqxx::row& r : txn.exec_params(
             "SELECT session, seq, version, model, created FROM models WHERE session = $1 ORDER BY seq", session))
      out.push_back({text(r[0]), integer(r[1]), static_cast<int>(integer(r[2])), json(r[3]), real(r[4])});
    return out;
  });
}

std::optional<ModelRecord> PostgresStore::latest_model(const std::string& session) const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::optional<ModelRecord> out;
    for (const pqxx::row& r : txn.exec_params(
             "SELECT session, seq, version, model, created FROM models WHERE session = $1 ORDER BY seq DESC LIMIT 1", session))
      out = ModelRecord{text(r[0]), integer(r[1]), static_cast<int>(integer(r[2])), json(r[3]), real(r[4])};
    return out;
  });
}

std::vector<StudyRecord> PostgresStore::study_records() const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::vector<StudyRecord> out;
    for (const pqxx::row& r :
         txn.exec("SELECT study.session, task, study.\"user\", scene, reranks, waypoints, seconds, self_score, top FROM study "
                  "JOIN sessions ON sessions.id = study.session "
                  "ORDER BY study.\"user\", sessions.created, study.session, task"))
      out.push_back({text(r[0]), static_cast<int>(integer(r[1])), text(r[2]), text(r[3]), static_cast<int>(integer(r[4])),
                     static_cast<int>(integer(r[5])), real(r[6]), static_cast<int>(integer(r[7])), text(r[8])});
    return out;
  });
}

void PostgresStore::add_cross_score(const CrossScoreRecord& score) {
  impl_->with_transaction([&](pqxx::work& txn) {
    txn.exec_params(
        "INSERT INTO cross_scores (session, task, rater, score, created) VALUES ($1, $2, $3, $4, $5::double precision)",
        score.session, score.task, score.rater, score.score, exact(score.created));
  });
}

std::vector<CrossScoreRecord> PostgresStore::cross_scores() const {
  return impl_->with_transaction([&](pqxx::work& txn) {
    std::vector<CrossScoreRecord> out;
    for (const pqxx::row& r : txn.exec("SELECT session, task, rater, score, created FROM cross_scores ORDER BY id"))
      out.push_back({text(r[0]), static_cast<int>(integer(r[1])), text(r[2]), static_cast<int>(integer(r[3])), real(r[4])});
    return out;
  });
}

bool PostgresStore::delete_session(const std::string& id) {
  return impl_->with_transaction([&](pqxx::work& txn) {
    if (txn.exec_params("SELECT 1 FROM sessions WHERE id = $1 FOR UPDATE", id).empty()) return false;
    // Children first (the foreign keys point to the session).
    for (const char* table : {"cross_scores", "study", "models", "events", "candidates"})
      txn.exec_params(std::string("DELETE FROM ") + table + " WHERE session = $1", id);
    txn.exec_params("DELETE FROM sessions WHERE id = $1", id);
    return true;
  });
}

std::int64_t PostgresStore::count(const std::string& table) const {
  check_store_table(table);
  return impl_->with_transaction([&](pqxx::work& txn) { return integer(txn.exec("SELECT COUNT(*) FROM " + table)[0][0]); });
}

std::unique_ptr<Store> open_store(const std::string& location, const StoreOptions& options) {
  if (is_postgres_uri(location)) return std::make_unique<PostgresStore>(location);
  return std::make_unique<SqliteStore>(location, options);
}

}  // namespace coactive
