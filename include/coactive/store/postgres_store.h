#pragma once

#include <memory>
#include <string>

#include "coactive/store/store.h"

namespace coactive {

/// The store in a PostgreSQL database (libpqxx), shared by any number of server processes: the
/// schema is that of SqliteStore's tables (created when missing, under an advisory lock so that
/// processes starting together do not race), appends to one session are serialised by a row
/// lock on the session, and an append whose expected last event is not the session's last is
/// refused with StoreConflict, so that a process never appends to a log it has not seen.
/// Thread-safe (one connection behind a lock; a lost connection is opened again on the next call).
class PostgresStore : public Store {
 public:
  /// Connects and creates the schema if needed.
  /// @param uri a libpq connection URI (postgresql://user\@host:port/db, or
  ///        postgresql:///db?host=/socket/dir&amp;port=5432, any libpq URI)
  /// @throws std::runtime_error naming the location without its password when the server
  ///         cannot be reached or the schema has another version
  explicit PostgresStore(const std::string& uri);
  ~PostgresStore() override;
  PostgresStore(const PostgresStore&) = delete;
  PostgresStore& operator=(const PostgresStore&) = delete;

  std::string location() const override;
  bool shared() const override { return true; }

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

/// A connection URI with its password (if any) taken out, for messages.
std::string uri_without_password(const std::string& uri);

}  // namespace coactive
