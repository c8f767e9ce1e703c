// A server starts on a store of sessions without rebuilding them: each is rebuilt on its first
// request and listed until then from its record and its last event's "after", exactly as it
// would be listed rebuilt.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.h"

// Last: it pulls in <httplib.h> (see there).
#include "running_server.h"

namespace coactive {
namespace {

using namespace server_testing;

TEST(LazySessions, AStoredSessionIsListedAsRebuiltAndRebuiltOnItsFirstRequest) {
  testing::TempDir dir;
  const auto db = dir.path() / "lazy.db";
  const std::string token = "operator-token-0123456789abcdef";
  auto with_token = [&](HttpServerOptions& o) { o.access_token = token; };
  std::string taught, finished, untouched, key;
  json listed, ranking_taught, ranking_untouched;
  {
    Running server(db, token, with_token);
    server.client().set_bearer_token_auth(token);
    // One taught (re-ranks, a neither answer, an undo), one with its only task satisfied, one
    // never answered.
    taught = create_default(server, "ana", 1);
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(server.post("/api/sessions/" + taught + "/tasks/0/rerank", {{"chosen", ranking(server, taught).back()["id"]}}).first, 200);
    ASSERT_EQ(server.post("/api/sessions/" + taught + "/tasks/0/neither", json::object()).first, 200);
    ASSERT_EQ(server.call("POST", "/api/sessions/" + taught + "/undo").first, 200);
    ASSERT_EQ(server.call("POST", "/api/sessions/" + taught + "/undo").first, 200);
    const auto created = server.post("/api/sessions", {{"user", "ben"}, {"scene", "default"}, {"candidates", 10}, {"seed", 2}});
    ASSERT_EQ(created.first, 201);
    finished = created.second["id"];
    key = created.second["participant_key"];
    ASSERT_EQ(server.post("/api/sessions/" + finished + "/tasks/0/satisfied", {{"score", 4}}).first, 200);
    untouched = create_default(server, "cy", 3);
    ranking_untouched = ranking(server, untouched);
    listed = server.call("GET", "/api/sessions").second;
    ranking_taught = ranking(server, taught);
    // Every stored event keeps the state after it.
    const json events = server.call("GET", "/api/sessions/" + taught + "/events").second["events"];
    ASSERT_EQ(events.size(), 6u);
    EXPECT_EQ(events.back()["data"]["after"], (json{{"events", 6}, {"current_task", 0}, {"model_version", 2}}));
  }
  Running server(db, token, with_token);
  server.client().set_bearer_token_auth(token);
  EXPECT_EQ(server.service().session_count(), 3u);
  EXPECT_EQ(server.service().loaded_session_count(), 0u);
  // Listed before any is rebuilt: the same document, and still nothing rebuilt.
  EXPECT_EQ(server.call("GET", "/api/sessions").second, listed);
  EXPECT_EQ(server.service().loaded_session_count(), 0u);
  ASSERT_EQ(listed["sessions"].size(), 3u);
  EXPECT_EQ(listed["sessions"][0]["model_version"], 2);
  EXPECT_EQ(listed["sessions"][1]["complete"], true);
  EXPECT_EQ(listed["sessions"][2]["events"], 0);
  // The first request rebuilds the one session it names, as it was.
  EXPECT_EQ(ranking(server, taught), ranking_taught);
  EXPECT_EQ(server.service().loaded_session_count(), 1u);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + taught + "/replay").second["equal"], true);
  // A participant's key reaches its session before it is rebuilt.
  {
    httplib::Client participant("127.0.0.1", server.port());
    participant.set_bearer_token_auth(key);
    const auto r = participant.Get(("/api/sessions/" + finished).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
  }
  // Feedback as the first request of a session; deletion of one never rebuilt.
  const auto answered = server.post("/api/sessions/" + untouched + "/tasks/0/rerank", {{"chosen", ranking_untouched.back()["id"]}, {"model_version", 0}});
  ASSERT_EQ(answered.first, 200) << answered.second.dump();
  EXPECT_EQ(server.service().loaded_session_count(), 3u);
  listed["sessions"][2]["events"] = 1;
  listed["sessions"][2]["model_version"] = answered.second["model_version"];
  EXPECT_EQ(server.call("GET", "/api/sessions").second, listed);
  ASSERT_EQ(server.call("DELETE", "/api/sessions/" + taught).first, 200);
  EXPECT_EQ(server.service().session_count(), 2u);
}

TEST(LazySessions, ASessionStoredWithoutTheStateAfterItsEventsIsRebuiltAtStart) {
  testing::TempDir dir;
  const auto db = dir.path() / "older.db";
  std::string id;
  json listed;
  {
    Running server(db);
    id = create_default(server);
    const json shown = ranking(server, id);
    ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", shown.back()["id"]}}).first, 200);
    // An event as an older build stored it: no "after".
    EventRecord event;
    event.session = id;
    event.kind = "neither";
    for (const json& entry : ranking(server, id)) event.ranking.push_back(entry["id"]);
    event.top = event.ranking.front();
    event.created = 1767225600.0;
    server.store().append_event(event);
  }
  Running server(db);
  EXPECT_EQ(server.service().loaded_session_count(), 1u);
  const json sessions = server.call("GET", "/api/sessions").second["sessions"];
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0]["events"], 2);
  EXPECT_EQ(sessions[0]["model_version"], 1);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["tasks"][0]["neither_answers"], 1);
}

TEST(LazySessions, IdleSessionsBeyondTheLimitLeaveMemoryAndComeBackAsTheyWere) {
  testing::TempDir dir;
  // Four sessions taught in turn, each twice; every request of the bounded server brings its
  // session back from the store.
  auto teach = [](Running& server, std::size_t most_loaded) {
    std::vector<std::string> ids;
    for (int k = 0; k < 4; ++k) {
      ids.push_back(create_default(server, "u" + std::to_string(k), k + 1));
      EXPECT_LE(server.service().loaded_session_count(), most_loaded);
    }
    for (int round = 0; round < 2; ++round)
      for (const std::string& id : ids) {
        const json shown = ranking(server, id);
        const auto r = server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", shown.back()["id"]}});
        EXPECT_EQ(r.first, 200) << r.second.dump();
        EXPECT_LE(server.service().loaded_session_count(), most_loaded);
      }
    std::vector<json> rankings;
    for (const std::string& id : ids) {
      rankings.push_back(ranking(server, id));
      EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
    }
    return std::make_pair(ids, rankings);
  };
  Running bounded(dir.path() / "bounded.db", "", {}, [](ServiceOptions& o) { o.max_loaded_sessions = 2; });
  Running roomy(dir.path() / "roomy.db");
  const auto [ids, rankings] = teach(bounded, 2);
  const auto [roomy_ids, roomy_rankings] = teach(roomy, 4);
  EXPECT_EQ(bounded.service().session_count(), 4u);
  EXPECT_EQ(bounded.service().loaded_session_count(), 2u);
  EXPECT_EQ(roomy.service().loaded_session_count(), 4u);
  // The same rankings as on a server that kept every session in memory, and the same list.
  EXPECT_EQ(rankings, roomy_rankings);
  json listed = bounded.call("GET", "/api/sessions").second["sessions"];
  json roomy_listed = roomy.call("GET", "/api/sessions").second["sessions"];
  ASSERT_EQ(listed.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(listed[k]["events"], 2);
    for (const char* field : {"id", "created"}) {
      listed[k].erase(field);
      roomy_listed[k].erase(field);
    }
  }
  EXPECT_EQ(listed, roomy_listed);
}

}  // namespace
}  // namespace coactive
