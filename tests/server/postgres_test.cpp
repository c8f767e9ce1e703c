// The PostgreSQL store against a private server started by the test: it keeps what the SQLite
// store keeps, bit for bit; an append after an event the writer has not seen is refused; and
// two servers (two services, as two processes would have) on one database serve the same
// sessions: what one creates, teaches or deletes the other sees, and feedback on a ranking
// that moved on in the other is a conflict. Also `coactive serve` in two processes at once.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/store/postgres_store.h"
#include "coactive/store/store.h"
#include "private_postgres.h"
#include "test_support.h"

// Last: it pulls in <httplib.h> (see there).
#include "running_server.h"

namespace coactive {
namespace {

using namespace server_testing;

#define COACTIVE_NEED_POSTGRES(server) \
  if (!(server).problem().empty()) GTEST_SKIP() << (server).problem()

/// Everything a store holds, in one document (for comparing two stores).
json contents(const Store& store, const std::vector<std::string>& ids) {
  json out = {{"sessions", json::array()}, {"study", json::array()}, {"cross", json::array()}};
  for (const SessionRecord& r : store.sessions()) out["sessions"].push_back({r.id, r.user, r.created, r.spec});
  for (const std::string& id : ids) {
    json session = {{"candidates", json::array()}, {"events", json::array()}, {"models", json::array()}};
    for (const CandidateRecord& c : store.candidates(id)) session["candidates"].push_back({c.task, c.created, c.trajectories});
    for (const EventRecord& e : store.events(id))
      session["events"].push_back({e.seq, e.task, e.kind, e.ranking, e.top, e.chosen, e.data, e.created});
    for (const ModelRecord& m : store.models(id)) session["models"].push_back({m.seq, m.version, m.model, m.created});
    // The events after each one: the tail of the log, by seq.
    session["after"] = json::array();
    for (const EventRecord& e : store.events(id)) {
      json tail = json::array();
      for (const EventRecord& later : store.events_after(id, e.seq)) tail.push_back(later.seq);
      session["after"].push_back(tail);
    }
    session["after_0"] = store.events_after(id, 0).size();
    const auto last = store.last_event_seq(id);
    session["last"] = last ? json(*last) : json(nullptr);
    const auto latest = store.latest_model(id);
    session["latest"] = latest ? json(latest->seq) : json(nullptr);
    out[id] = session;
  }
  for (const StudyRecord& r : store.study_records())
    out["study"].push_back({r.session, r.task, r.user, r.scene, r.reranks, r.waypoints, r.seconds, r.self_score, r.top});
  for (const CrossScoreRecord& c : store.cross_scores()) out["cross"].push_back({c.session, c.task, c.rater, c.score, c.created});
  for (const char* table : {"sessions", "candidates", "events", "models", "study", "cross_scores"})
    out["count"][table] = store.count(table);
  return out;
}

/// The same writes on any store.
void write_sample(Store& store) {
  // Times and values whose decimal forms are long: they must come back as the same doubles.
  const double t = 1767225600.0 + 1.0 / 3.0;
  const json spec = {{"seed", 7}, {"w", {0.1 + 0.2, 1e-300, -2.5e17, 1.0 / 7.0}}, {"name", "caf\xc3\xa9 \"quoted\""}};
  store.create_session({"s-a", "ana", t, spec}, {{"s-a", 0, t, {{"trajectories", json::array({1, 2})}}}},
                       {"s-a", 0, 0, {{"w", {0.0, 1.0 / 3.0}}}, t});
  store.create_session({"s-b", "ben", t + 1.0, {{"seed", 1}}}, {}, {"s-b", 0, 0, json::object(), t + 1.0});
  EventRecord e{0, "s-a", 0, "rerank", {"c1", "c2"}, "c1", "c2", {{"x", 0.1}}, t + 2.0};
  EventSideEffects effects;
  effects.model = ModelRecord{"s-a", 0, 1, {{"w", {0.5, -1.0 / 3.0}}}, t + 2.0};
  effects.expected_last_seq = 0;
  const std::int64_t first = store.append_event(e, effects);
  e.kind = "satisfied";
  e.data = {{"score", 4}};
  EventSideEffects satisfied;
  satisfied.study = StudyRecord{"s-a", 0, "ana", "default", 1, 0, 12.345678901234567, 4, "c2"};
  satisfied.expected_last_seq = first;
  store.append_event(e, satisfied);
  store.add_cross_score({"s-a", 0, "ben", 5, t + 3.0});
  e.session = "s-b";
  e.kind = "rerank";
  store.append_event(e);
}

TEST(PostgresStore, KeepsWhatTheSqliteStoreKeepsBitForBit) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  testing::TempDir dir;
  SqliteStore sqlite(dir.path() / "reference.db");
  PostgresStore postgres(server.uri());
  EXPECT_TRUE(postgres.shared());
  EXPECT_FALSE(sqlite.shared());
  write_sample(sqlite);
  write_sample(postgres);
  const std::vector<std::string> ids = {"s-a", "s-b", "nobody"};
  EXPECT_EQ(contents(postgres, ids), contents(sqlite, ids));
  EXPECT_EQ(postgres.events("").size(), 3u);
  // A second connection (another process's) reads the same, and the schema is not made twice.
  PostgresStore again(server.uri());
  EXPECT_EQ(contents(again, ids), contents(sqlite, ids));
  // Deletion removes every row of the session, in both.
  EXPECT_TRUE(sqlite.delete_session("s-a"));
  EXPECT_TRUE(again.delete_session("s-a"));
  EXPECT_FALSE(postgres.delete_session("s-a"));
  EXPECT_EQ(contents(postgres, ids), contents(sqlite, ids));
  EXPECT_FALSE(postgres.last_event_seq("s-a").has_value());
  EXPECT_THROW(postgres.count("pg_user"), std::invalid_argument);
}

TEST(PostgresStore, AnAppendAfterAnUnseenEventIsAConflictAndStoresNothing) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  PostgresStore one(server.uri()), other(server.uri());
  one.create_session({"s", "ana", 1.0, json::object()}, {}, {"s", 0, 0, json::object(), 1.0});
  EventRecord e{0, "s", 0, "rerank", {"a", "b"}, "a", "b", json::object(), 2.0};
  EventSideEffects seen;
  seen.expected_last_seq = 0;
  const std::int64_t first = one.append_event(e, seen);
  EXPECT_EQ(other.last_event_seq("s"), first);
  // The other writer still believes the log is empty.
  EXPECT_THROW(other.append_event(e, seen), StoreConflict);
  EXPECT_EQ(one.count("events"), 1);
  seen.expected_last_seq = first;
  EXPECT_GT(other.append_event(e, seen), first);
  // A session deleted by one writer cannot be appended to by the other.
  EXPECT_TRUE(one.delete_session("s"));
  EXPECT_THROW(other.append_event(e), StoreConflict);
  // A server that is not there: a message naming the location, without its password.
  try {
    PostgresStore missing("postgresql://coactive:secret@127.0.0.1:1/none?connect_timeout=2");
    ADD_FAILURE() << "connected to nothing";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("postgresql://coactive@127.0.0.1:1/none"), std::string::npos) << message;
    EXPECT_EQ(message.find("secret"), std::string::npos) << message;
  }
}

TEST(ServerOnPostgres, TwoServersServeTheSameSessions) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  Running a(std::make_unique<PostgresStore>(server.uri()));
  Running b(std::make_unique<PostgresStore>(server.uri()));
  const std::string id = create_default(a, "ana");
  // Created on a, served by b: the same candidates and ranking.
  ASSERT_EQ(b.call("GET", "/api/sessions/" + id).first, 200);
  EXPECT_EQ(ranking(b, id), ranking(a, id));
  // Taught on a: b serves the new ranking.
  const json shown = ranking(a, id);
  ASSERT_EQ(a.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", shown.back()["id"]}}).first, 200);
  EXPECT_EQ(ranking(b, id), ranking(a, id));
  EXPECT_EQ(b.call("GET", "/api/sessions/" + id).second["model_version"], 1);
  // Feedback on b against the ranking a showed before is refused; on the current one accepted.
  const auto stale = b.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", shown.back()["id"]}, {"model_version", 0}});
  expect_error(stale, 409, "model_version");
  const json now = ranking(b, id);
  ASSERT_EQ(b.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", now.back()["id"]}, {"model_version", 1}}).first, 200);
  EXPECT_EQ(ranking(a, id), ranking(b, id));
  EXPECT_EQ(a.call("GET", "/api/sessions/" + id).second["model_version"], 2);
  // A waypoint correction and an undo on a, several re-ranks on b: each process brings the
  // session up to date with the other's events (the correction's trajectory included).
  const std::string base = ranking(a, id).front()["id"];
  const json trajectory = a.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/" + base).second;
  std::vector<double> q = trajectory["waypoints"][5]["q"];
  q[0] += 0.01;
  const auto corrected = a.post("/api/sessions/" + id + "/tasks/0/waypoint", {{"trajectory", base}, {"index", 5}, {"q", q}});
  ASSERT_EQ(corrected.first, 200) << corrected.second.dump();
  EXPECT_EQ(ranking(b, id), ranking(a, id));
  EXPECT_EQ(b.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/w1").first, 200);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(b.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", ranking(b, id).back()["id"]}}).first, 200);
  const json version_before = b.call("GET", "/api/sessions/" + id + "/version").second;
  ASSERT_EQ(a.call("POST", "/api/sessions/" + id + "/undo").first, 200);
  // What a page on b polls tells it of the undo on a.
  const json version_after = b.call("GET", "/api/sessions/" + id + "/version").second;
  EXPECT_EQ(version_after["events"], version_before["events"].get<int>() + 1);
  EXPECT_EQ(version_after["last_event"]["kind"], "undo");
  EXPECT_EQ(version_after["model_version"], version_before["model_version"].get<int>() - 1);
  EXPECT_EQ(ranking(b, id), ranking(a, id));
  EXPECT_EQ(b.call("GET", "/api/sessions/" + id).second["model_version"], a.call("GET", "/api/sessions/" + id).second["model_version"]);
  EXPECT_EQ(a.call("GET", "/api/sessions/" + id).second["model_version"], 5);
  // Both replays equal the live model; the event log is one.
  EXPECT_EQ(a.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
  EXPECT_EQ(b.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
  EXPECT_EQ(a.call("GET", "/api/sessions/" + id + "/events").second, b.call("GET", "/api/sessions/" + id + "/events").second);
  // The list of sessions is every process's, in the order of creation.
  const std::string second = create_default(b, "ben", 2);
  const json listed_a = a.call("GET", "/api/sessions").second["sessions"];
  const json listed_b = b.call("GET", "/api/sessions").second["sessions"];
  ASSERT_EQ(listed_a.size(), 2u);
  EXPECT_EQ(listed_a, listed_b);
  EXPECT_EQ(listed_a[0]["id"], id);
  EXPECT_EQ(listed_a[1]["id"], second);
  // Deleted on b: gone from a too.
  ASSERT_EQ(b.call("DELETE", "/api/sessions/" + id).first, 200);
  expect_error(a.call("GET", "/api/sessions/" + id), 404, "session");
  EXPECT_EQ(a.call("GET", "/api/sessions").second["sessions"].size(), 1u);
}

TEST(ServerOnPostgres, AParticipantsKeyWorksOnEveryServer) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  const std::string token = "operator-token-0123456789abcdef";
  auto with_token = [&](HttpServerOptions& o) { o.access_token = token; };
  Running a(std::make_unique<PostgresStore>(server.uri()), token, with_token);
  Running b(std::make_unique<PostgresStore>(server.uri()), token, with_token);
  a.client().set_bearer_token_auth(token);
  const auto created = a.post("/api/sessions", {{"user", "p1"}, {"scene", "default"}, {"candidates", 6}});
  ASSERT_EQ(created.first, 201) << created.second.dump();
  const std::string id = created.second["id"], key = created.second["participant_key"];
  b.client().set_bearer_token_auth(key);
  EXPECT_EQ(b.call("GET", "/api/sessions/" + id).first, 200);
  EXPECT_EQ(b.call("GET", "/api/sessions").first, 403);
}

TEST(ServerOnPostgres, TwoServeProcessesOnOneDatabase) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  // The first creates its default session on the empty database, the second finds it there.
  const auto [first, first_port] = start_cli_server(server.uri());
  const auto [second, second_port] = start_cli_server(server.uri());
  ASSERT_GT(first_port, 0);
  ASSERT_GT(second_port, 0);
  httplib::Client one("127.0.0.1", first_port), two("127.0.0.1", second_port);
  one.set_read_timeout(60, 0);
  two.set_read_timeout(60, 0);
  const auto created = one.Post("/api/sessions", json({{"scene", "default"}, {"user", "ana"}}).dump(), "application/json");
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const std::string id = json::parse(created->body)["id"];
  const auto ranked = two.Get(("/api/sessions/" + id + "/tasks/0/ranking").c_str());
  ASSERT_TRUE(ranked);
  ASSERT_EQ(ranked->status, 200) << ranked->body;
  const json ranking_two = json::parse(ranked->body)["ranking"];
  const auto fed = two.Post(("/api/sessions/" + id + "/tasks/0/rerank").c_str(),
                            json({{"chosen", ranking_two.back()["id"]}}).dump(), "application/json");
  ASSERT_TRUE(fed);
  EXPECT_EQ(fed->status, 200) << fed->body;
  const auto after = one.Get(("/api/sessions/" + id).c_str());
  ASSERT_TRUE(after);
  EXPECT_EQ(json::parse(after->body)["model_version"], 1);
  for (const pid_t pid : {first, second}) {
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status)) << status;
  }
}

TEST(ServerOnPostgres, ACrowdOnTwoProcessesLosesNothingWhenOneIsKilled) {
  PrivatePostgres server;
  COACTIVE_NEED_POSTGRES(server);
  // `bench load`: two serve processes on the database, clients on both, the first killed with
  // SIGKILL half way; every acknowledged event must be in the store, and no request fail but
  // the 422 of a candidate another client made the top.
  const std::string command = std::string(COACTIVE_CLI_PATH) + " bench load --json --processes 2 --db '" + server.uri() +
                              "' --sessions 4 --clients 4 --requests 80 --candidates 5 --kill-after 40 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  const json doc = json::parse(out.substr(out.find('{')));
  EXPECT_EQ(doc["processes"], 2);
  EXPECT_EQ(doc["killed_after"], 40);
  EXPECT_EQ(doc["crowd"]["errors"], 0) << doc["crowd"].dump();
  EXPECT_EQ(doc["crowd"]["requests"], 80);
  EXPECT_EQ(doc["store_check"]["lost"], 0);
  EXPECT_GE(doc["store_check"]["stored"].get<std::size_t>(), doc["store_check"]["acknowledged"].get<std::size_t>());
  EXPECT_EQ(doc["store_check"]["acknowledged"].get<std::size_t>(),
            80u + doc["crowd"]["statuses"]["200"].get<std::size_t>());  // the lone client's 80, the crowd's 200s
  // The benchmark's sessions are deleted from the database at the end.
  PostgresStore store(server.uri());
  EXPECT_EQ(store.count("sessions"), 0);
}

}  // namespace
}  // namespace coactive
