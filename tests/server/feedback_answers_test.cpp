// The "about equal / neither" answer: stored with the ranking shown, counted per task, taken
// back by undo, no change to the model; and its bad requests.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.h"

// Last: it pulls in <httplib.h> (see there).
#include "running_server.h"

namespace coactive {
namespace {

using namespace server_testing;

TEST(ServerFeedback, NeitherIsStoredCountedUndoneAndLeavesTheModel) {
  testing::TempDir dir;
  const auto db = dir.path() / "neither.db";
  std::string id;
  json before;
  {
    Running server(db);
    id = create_default(server);
    before = ranking(server, id);
    const std::string path = "/api/sessions/" + id + "/tasks/0/neither";
    const auto r = server.post(path, {{"model_version", 0}});
    ASSERT_EQ(r.first, 200) << r.second.dump();
    EXPECT_EQ(r.second["model_version"], 0);
    EXPECT_EQ(r.second["neither_answers"], 1);
    EXPECT_EQ(r.second["ranking"], before);  // the model did not move
    const json events = server.call("GET", "/api/sessions/" + id + "/events").second["events"];
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0]["kind"], "neither");
    EXPECT_EQ(events[0]["top"], before[0]["id"]);
    EXPECT_EQ(events[0]["ranking"].size(), before.size());
    EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["tasks"][0]["neither_answers"], 1);
    // Bad requests: unknown fields, a stale model version (409 with the current ranking).
    expect_error(server.post(path, {{"chosen", "c01"}}), 400);
    ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", before.back()["id"]}}).first, 200);
    const auto stale = server.post(path, {{"model_version", 0}});
    expect_error(stale, 409, "model_version");
    EXPECT_TRUE(stale.second.contains("ranking"));
    // Undo takes back the re-rank, then the answer.
    ASSERT_EQ(server.call("POST", "/api/sessions/" + id + "/undo").first, 200);
    ASSERT_EQ(server.call("POST", "/api/sessions/" + id + "/undo").first, 200);
    EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["tasks"][0]["neither_answers"], 0);
    ASSERT_EQ(server.post(path, json::object()).first, 200);
  }
  // A restart replays it.
  Running server(db);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["tasks"][0]["neither_answers"], 1);
  EXPECT_EQ(ranking(server, id), before);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
}

TEST(ServerSession, VersionSaysWhenTheSessionChanged) {
  testing::TempDir dir;
  Running server(dir.path() / "version.db");
  const std::string id = create_default(server);
  const std::string path = "/api/sessions/" + id + "/version";
  auto r = server.call("GET", path);
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second, (json{{"session", id}, {"events", 0}, {"last_event", nullptr}, {"model_version", 0},
                            {"current_task", 0}, {"complete", false}}));
  // A re-rank moves the model; a neither answer adds an event and leaves the model.
  const json shown = ranking(server, id);
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", shown.back()["id"]}}).first, 200);
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/neither", json::object()).first, 200);
  r = server.call("GET", path);
  ASSERT_EQ(r.first, 200);
  EXPECT_EQ(r.second["events"], 2);
  EXPECT_EQ(r.second["model_version"], 1);
  EXPECT_EQ(r.second["last_event"]["kind"], "neither");
  EXPECT_EQ(r.second["last_event"]["task"], 0);
  const json events = server.call("GET", "/api/sessions/" + id + "/events").second["events"];
  EXPECT_EQ(r.second["last_event"]["seq"], events.back()["seq"]);
  EXPECT_EQ(r.second["last_event"]["created"], events.back()["created"]);
  // Satisfied with its only task: the session is complete.
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 4}}).first, 200);
  r = server.call("GET", path);
  EXPECT_EQ(r.second["complete"], true);
  EXPECT_EQ(r.second["current_task"], 1);
  // Only GET; an unknown session is 404.
  expect_error(server.post(path, json::object()), 405);
  expect_error(server.call("GET", "/api/sessions/nosuchsession/version"), 404, "session");
}

}  // namespace
}  // namespace coactive
