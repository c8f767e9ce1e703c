// The server against a running instance on loopback: every route, bad input, restart, replay,
// and a SIGKILL in the middle of a stream of feedback.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <regex>
#include <set>
#include <thread>
#include <tuple>

#include <openssl/evp.h>
#include <sqlite3.h>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/core/json_input.h"
#include "coactive/core/random.h"
#include "coactive/core/resources.h"
#include "coactive/core/scene.h"
#include "coactive/features/features.h"
#include "coactive/learning/learner.h"
#include "coactive/robot/robot_model.h"
#include "coactive/server/http_server.h"
#include "coactive/server/service.h"
#include "coactive/store/store.h"
#include "test_support.h"

// Last: it pulls in <httplib.h>, whose <resolv.h> defines a _res macro that breaks Eigen headers
// included after it.
#include "running_server.h"

namespace coactive {
namespace {

using namespace server_testing;

using nlohmann::json;

TEST(Store, SchemaWalAndAtomicAppend) {
  testing::TempDir dir;
  const auto path = dir.path() / "store.db";
  {
    SqliteStore store(path);
    store.create_session({"s1", "alice", 1.0, {{"x", 1}}}, {{"s1", 0, 1.0, json::array()}}, {"s1", 0, 0, {{"w", {0.0}}}, 1.0});
    EventRecord e;
    e.session = "s1";
    e.kind = "rerank";
    e.ranking = {"a", "b"};
    e.top = "a";
    e.chosen = "b";
    e.created = 2.0;
    EventSideEffects effects;
    effects.model = ModelRecord{"s1", 0, 1, {{"w", {0.5}}}, 2.0};
    EXPECT_EQ(store.append_event(e, effects), 1);
    // An event of an unknown session violates the foreign key: nothing of it is stored.
    e.session = "nope";
    EXPECT_THROW(store.append_event(e, effects), std::runtime_error);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &stmt, nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)), "wal");
  sqlite3_finalize(stmt);
  sqlite3_prepare_v2(db, "SELECT version FROM schema_version", -1, &stmt, nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), kStoreSchemaVersion);
  sqlite3_finalize(stmt);
  sqlite3_close(db);

  SqliteStore store(path);
  const auto events = store.events("s1");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ranking, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(events[0].chosen, "b");
  // The events after one: none after the last, the whole log after 0.
  EXPECT_EQ(store.events_after("s1", 0).size(), 1u);
  EXPECT_EQ(store.events_after("s1", 0)[0].seq, events[0].seq);
  EXPECT_TRUE(store.events_after("s1", events[0].seq).empty());
  EXPECT_TRUE(store.events_after("nobody", 0).empty());
  EXPECT_EQ(store.count("events"), 1);
  EXPECT_EQ(store.models("s1").size(), 2u);
  EXPECT_EQ(store.latest_model("s1")->model["w"][0], 0.5);

  // Sessions come back in the order they were stored, whatever their creation times (a
  // session's time is taken before its id) and however their ids sort as text.
  for (const auto& [id, created] : std::vector<std::pair<std::string, double>>{{"s9", 5.0}, {"s10", 4.0}, {"s2", 4.5}})
    store.create_session({id, "bo", created, {{"x", 1}}}, {{id, 0, created, json::array()}}, {id, 0, 0, {{"w", {0.0}}}, created});
  std::vector<std::string> ids;
  for (const SessionRecord& r : store.sessions()) ids.push_back(r.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"s1", "s9", "s10", "s2"}));
}

TEST(ServerApi, EveryRouteOfASession) {
  testing::TempDir dir;
  Running server(dir.path() / "api.db");
  auto index = server.call("GET", "/api");
  EXPECT_EQ(index.first, 200);
  EXPECT_GT(index.second["routes"].size(), 20u);
  const auto scenes = server.call("GET", "/api/scenes");
  EXPECT_EQ(scenes.first, 200);
  const auto scene_names = scenes.second["scenes"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(scene_names.begin(), scene_names.end(), "default"), scene_names.end());
  EXPECT_EQ(scenes.second["suites"].size(), 2u);

  const std::string id = create_default(server);
  // Ids are unguessable: 128 random bits.
  EXPECT_TRUE(std::regex_match(id, std::regex("s[0-9a-f]{32}"))) << id;
  auto session = server.call("GET", "/api/sessions/" + id);
  EXPECT_EQ(session.first, 200);
  EXPECT_EQ(session.second["user"], "alice");
  EXPECT_EQ(session.second["robot"], "pr2");
  EXPECT_EQ(session.second["current_task"], 0);
  EXPECT_EQ(session.second["tasks"][0]["candidates"], 10);
  EXPECT_EQ(server.call("GET", "/api/sessions").second["sessions"].size(), 1u);

  // The initial model is w = 0: every score 0.
  json ranked = ranking(server, id);
  ASSERT_EQ(ranked.size(), 10u);
  for (const auto& entry : ranked) EXPECT_EQ(entry["score"], 0.0);
  const auto task = server.call("GET", "/api/sessions/" + id + "/tasks/0?trajectories=1");
  EXPECT_EQ(task.first, 200);
  EXPECT_EQ(task.second["trajectories"].size(), 10u);
  EXPECT_EQ(task.second["status"], "current");
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/tasks").second["tasks"].size(), 1u);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories").second["trajectories"].size(), 10u);

  // Re-rank: the chosen trajectory now scores above the old top (w = phi(chosen) - phi(top)).
  const std::string top = ranked.front()["id"], chosen = ranked.back()["id"];
  auto r = server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["model_version"], 1);
  EXPECT_EQ(r.second["previous_top"], top);
  std::map<std::string, double> score;
  for (const auto& entry : r.second["ranking"]) score[entry["id"].get<std::string>()] = entry["score"].get<double>();
  EXPECT_GT(score[chosen], score[top]);
  // Why: the reasons add up to the difference of the two scores the ranking shows.
  const auto why = server.call("GET", "/api/sessions/" + id + "/tasks/0/explain?a=" + chosen + "&b=" + top);
  ASSERT_EQ(why.first, 200) << why.second.dump();
  EXPECT_NEAR(why.second["difference"].get<double>(), score[chosen] - score[top], 1e-9);
  double total = 0.0;
  for (const auto& g : why.second["groups"]) total += g["contribution"].get<double>();
  EXPECT_NEAR(total, score[chosen] - score[top], 1e-9);
  EXPECT_FALSE(why.second["sentences"].empty());
  EXPECT_EQ(why.second["model_version"], 1);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/tasks/0/explain?a=" + chosen).first, 400);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/tasks/0/explain?a=nothing&b=" + top).first, 404);

  // Waypoint correction by joint values: the via configuration is kept exactly.
  ranked = r.second["ranking"];
  const std::string base = ranked.front()["id"];
  const json trajectory = server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/" + base).second;
  std::vector<double> q = trajectory["waypoints"][25]["q"];
  q[0] += 0.01;
  r = server.post("/api/sessions/" + id + "/tasks/0/waypoint", {{"trajectory", base}, {"index", 25}, {"q", q}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["trajectory"]["id"], "w1");
  EXPECT_EQ(r.second["model_version"], 2);
  const std::size_t via = r.second["via_index"];
  for (std::size_t j = 0; j < q.size(); ++j)
    EXPECT_NEAR(r.second["trajectory"]["waypoints"][via]["q"][j].get<double>(), q[j], 1e-9);
  EXPECT_EQ(r.second["ranking"].size(), 11u);
  // The correction is local: waypoints 5 or more from the moved one are as they were.
  EXPECT_EQ(via, 25u);
  EXPECT_EQ(r.second["changed"], json::array({21, 29}));
  for (std::size_t i = 0; i < trajectory["waypoints"].size(); ++i)
    if (i < 21 || i > 29) {
      EXPECT_EQ(r.second["trajectory"]["waypoints"][i]["q"], trajectory["waypoints"][i]["q"]) << i;
    }

  // A preview of a correction by a tool pose 1 cm higher: where the arm goes and how the path
  // bends, stored nowhere.
  json raised = trajectory["waypoints"][20]["tool"];
  raised["position"][2] = raised["position"][2].get<double>() + 0.01;
  const std::string preview_path = "/api/sessions/" + id + "/tasks/0/waypoint/preview";
  r = server.post(preview_path, {{"trajectory", base}, {"index", 20}, {"tool", raised}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_TRUE(r.second["reachable"].get<bool>()) << r.second.dump();
  EXPECT_TRUE(r.second["bend"].get<bool>()) << r.second.dump();
  EXPECT_EQ(r.second["changed"], json::array({16, 24}));
  ASSERT_EQ(r.second["tool_path"].size(), 9u);
  EXPECT_NEAR(r.second["tool_path"][4][2].get<double>(), raised["position"][2].get<double>(), 1e-4);  // IK tolerance
  EXPECT_GT(r.second["max_deviation"].get<double>(), 0.009);
  EXPECT_LT(r.second["max_deviation"].get<double>(), 0.011);
  EXPECT_EQ(r.second["q"].size(), q.size());
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["model_version"], 2);
  // Out of reach: not an error, the reason in words.
  json far = raised;
  far["position"][0] = 5.0;
  r = server.post(preview_path, {{"trajectory", base}, {"index", 20}, {"tool", far}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_FALSE(r.second["reachable"].get<bool>());
  EXPECT_NE(r.second["reason"].get<std::string>().find("unreachable"), std::string::npos) << r.second.dump();
  EXPECT_EQ(server.post(preview_path, {{"trajectory", base}, {"index", 0}, {"tool", raised}}).first, 400);
  EXPECT_EQ(server.post(preview_path, {{"trajectory", base}, {"index", 20}}).first, 400);
  EXPECT_EQ(server.post("/api/sessions/" + id + "/tasks/0/waypoint/other", {{"trajectory", base}}).first, 404);

  // Waypoint correction by a tool pose (IK seeded from the waypoint).
  const json tool = trajectory["waypoints"][20]["tool"];
  r = server.post("/api/sessions/" + id + "/tasks/0/waypoint", {{"trajectory", base}, {"index", 20}, {"tool", tool}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["trajectory"]["id"], "w2");
  EXPECT_EQ(r.second["ranking"].size(), 12u);

  // Undo the last correction: back to 11 candidates, model version 2.
  r = server.call("POST", "/api/sessions/" + id + "/undo");
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["undone"]["kind"], "waypoint");
  EXPECT_EQ(r.second["ranking"].size(), 11u);
  EXPECT_EQ(r.second["session"]["model_version"], 2);

  // Model: TPP, 271 weights; the export is a model file load_tpp_model reads.
  const auto model = server.call("GET", "/api/sessions/" + id + "/model");
  EXPECT_EQ(model.first, 200);
  EXPECT_EQ(model.second["version"], 2);
  const auto exported = server.call("GET", "/api/sessions/" + id + "/model/export");
  EXPECT_EQ(exported.first, 200);
  const Scene scene = default_scene();
  std::vector<std::string> names;
  for (const auto& info : feature_table(scene.vocabulary)) names.push_back(info.name);
  FeatureScaling scaling;
  const auto tpp = load_tpp_model(JsonField(exported.second, "export"), names, scaling);
  EXPECT_EQ(tpp->weights().size(), 271);
  EXPECT_GT(tpp->weights().norm(), 0.0);

  // Satisfied: the task closes, feedback on it is refused, a cross score is recorded.
  r = server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 4}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["session"]["complete"], true);
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}}), 409, "task");
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/cross", {{"rater", "alice"}, {"score", 3}}), 422, "rater");
  r = server.post("/api/sessions/" + id + "/tasks/0/cross", {{"rater", "bob"}, {"score", 3}});
  EXPECT_EQ(r.first, 201) << r.second.dump();

  const auto study = server.call("GET", "/api/study");
  ASSERT_EQ(study.first, 200);
  ASSERT_EQ(study.second["records"].size(), 1u);
  const json& record = study.second["records"][0];
  EXPECT_EQ(record["user"], "alice");
  EXPECT_EQ(record["rerank_feedbacks"], 1);
  EXPECT_EQ(record["waypoint_feedbacks"], 1);
  EXPECT_EQ(record["self_score"], 4);
  EXPECT_EQ(record["cross_score"], 3.0);
  EXPECT_GE(record["seconds_to_satisfaction"].get<double>(), 0.0);
  EXPECT_EQ(study.second["users"][0]["self_score"]["mean"], 4.0);
  auto csv = server.client().Get("/api/study.csv");
  ASSERT_TRUE(csv);
  EXPECT_EQ(csv->status, 200);
  EXPECT_NE(csv->body.find("alice," + id + ",0,kitchen-cup-past-laptop,1,1,"), std::string::npos) << csv->body;
  auto table = server.client().Get("/api/study/table");
  ASSERT_TRUE(table);
  EXPECT_NE(table->body.find("| alice | 1 | 1.0 ± 0.0 | 1.0 ± 0.0 |"), std::string::npos) << table->body;

  // Undo the satisfaction: the task is open again and its study record gone.
  r = server.call("POST", "/api/sessions/" + id + "/undo");
  ASSERT_EQ(r.first, 200);
  EXPECT_EQ(r.second["undone"]["kind"], "satisfied");
  EXPECT_EQ(server.call("GET", "/api/study").second["records"].size(), 0u);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/tasks/0").second["status"], "current");
  // Bob rated the trajectory learned then: his score goes with that satisfaction, kept in the
  // undo event, and is not credited to the next one.
  EXPECT_EQ(server.store().count("cross_scores"), 0);
  {
    const json undo_event = server.call("GET", "/api/sessions/" + id + "/events").second["events"].back();
    ASSERT_EQ(undo_event["kind"], "undo");
    ASSERT_EQ(undo_event["data"]["removed_cross_scores"].size(), 1u) << undo_event.dump();
    EXPECT_EQ(undo_event["data"]["removed_cross_scores"][0]["rater"], "bob");
    EXPECT_EQ(undo_event["data"]["removed_cross_scores"][0]["score"], 3);
  }
  r = server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 5}});
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_TRUE(server.call("GET", "/api/study").second["records"][0]["cross_score"].is_null())
      << server.call("GET", "/api/study").second.dump();
  r = server.call("POST", "/api/sessions/" + id + "/undo");
  ASSERT_EQ(r.first, 200);

  auto events = server.call("GET", "/api/sessions/" + id + "/events");
  EXPECT_EQ(events.second["events"].size(), 8u);
  auto urdf = server.client().Get(("/api/sessions/" + id + "/robot.urdf").c_str());
  ASSERT_TRUE(urdf);
  EXPECT_EQ(urdf->status, 200);
  EXPECT_NE(urdf->body.find("<robot"), std::string::npos);
  expect_error(server.call("GET", "/api/sessions/" + id + "/meshes/pr2_description/meshes/x.stl"), 404, "path");
  auto page = server.client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("coactive"), std::string::npos);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
}

TEST(ServerApi, StudySessionOfSuiteTasks) {
  testing::TempDir dir;
  Running server(dir.path() / "study.db");
  const auto scenes = server.call("GET", "/api/scenes").second;
  const json& grocery = scenes["suites"][1];
  ASSERT_EQ(grocery["name"], "grocery");
  const std::string t0 = grocery["tasks"][0]["id"], t1 = grocery["tasks"][1]["id"];
  auto r = server.post("/api/sessions", {{"user", "carol"}, {"suite", "grocery"}, {"tasks", {t0, t1}}, {"candidates", 6}});
  ASSERT_EQ(r.first, 201) << r.second.dump();
  const std::string id = r.second["id"];
  EXPECT_EQ(r.second["robot"], "baxter");
  ASSERT_EQ(r.second["tasks"].size(), 2u);
  EXPECT_EQ(r.second["tasks"][1]["status"], "pending");
  EXPECT_EQ(r.second["tasks"][0]["presented"], r.second["created"]);  // the clock runs from creation ...
  EXPECT_FALSE(r.second["tasks"][0]["shown"].get<bool>());
  EXPECT_TRUE(r.second["tasks"][1]["presented"].is_null());
  const std::string chosen = ranking(server, id, 1).back()["id"];
  expect_error(server.post("/api/sessions/" + id + "/tasks/1/rerank", {{"chosen", chosen}}), 409, "task");
  // ... until the page first shows the task: then from that display.
  const std::string base = "/api/sessions/" + id;
  expect_error(server.post(base + "/tasks/1/shown", json::object()), 409, "task");
  r = server.post(base + "/tasks/0/shown", json::object());
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_TRUE(r.second["stored"].get<bool>());
  auto events = server.call("GET", base + "/events").second["events"];
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["kind"], "shown");
  EXPECT_EQ(r.second["presented"], events[0]["created"]);
  r = server.post(base + "/tasks/0/shown", json::object());  // shown again: nothing stored
  EXPECT_FALSE(r.second["stored"].get<bool>());
  EXPECT_EQ(r.second["presented"], events[0]["created"]);
  EXPECT_EQ(server.call("GET", base + "/events").second["events"].size(), 1u);
  auto session = server.call("GET", base).second;
  EXPECT_EQ(session["tasks"][0]["presented"], events[0]["created"]);
  EXPECT_TRUE(session["tasks"][0]["shown"].get<bool>());
  EXPECT_FALSE(session["can_undo"].get<bool>());  // a display is not feedback: nothing to undo
  expect_error(server.post(base + "/undo", json::object()), 409);
  expect_error(server.post(base + "/tasks/0/shown", {{"at", 1}}), 400, "at");
  EXPECT_EQ(server.post(base + "/tasks/0/satisfied", {{"score", 5}}).first, 200);
  EXPECT_EQ(server.post(base + "/tasks/1/shown", json::object()).first, 200);
  EXPECT_EQ(server.post(base + "/tasks/1/rerank", {{"chosen", chosen}}).first, 200);
  EXPECT_EQ(server.post(base + "/tasks/1/satisfied", {{"score", 2}}).first, 200);
  // Undo takes back the satisfaction, not the display; satisfied again, the clock is the display's.
  r = server.post(base + "/undo", json::object());
  ASSERT_EQ(r.first, 200) << r.second.dump();
  EXPECT_EQ(r.second["undone"]["kind"], "satisfied");
  EXPECT_EQ(server.post(base + "/tasks/1/satisfied", {{"score", 2}}).first, 200);
  events = server.call("GET", base + "/events").second["events"];
  ASSERT_EQ(events.size(), 7u);  // shown, satisfied, shown, rerank, satisfied, undo, satisfied
  const auto study = server.call("GET", "/api/study").second;
  ASSERT_EQ(study["records"].size(), 2u);
  EXPECT_EQ(study["records"][1]["rerank_feedbacks"], 1);
  EXPECT_DOUBLE_EQ(study["records"][0]["seconds_to_satisfaction"].get<double>(),
                   events[1]["created"].get<double>() - events[0]["created"].get<double>());
  EXPECT_DOUBLE_EQ(study["records"][1]["seconds_to_satisfaction"].get<double>(),
                   events[6]["created"].get<double>() - events[2]["created"].get<double>());
  EXPECT_EQ(study["users"][0]["self_score"]["mean"], 3.5);
  EXPECT_NEAR(study["users"][0]["self_score"]["sd"].get<double>(), std::sqrt(4.5), 1e-12);
}

TEST(ServerApi, SceneJsonTasksAndTheirRobot) {
  testing::TempDir dir;
  Running server(dir.path() / "scenes.db");
  const auto before = counts(server.store());
  expect_error(server.post("/api/sessions", {{"robot", "baxter"}, {"scene", "default"}, {"candidates", 4}}), 400, "robot");
  EXPECT_EQ(counts(server.store()), before);
  auto r = server.post("/api/sessions", {{"user", "frank"},
                                         {"robot", "pr2"},
                                         {"candidates", 4},
                                         {"tasks", {{{"scene", testing::minimal_scene()}}, "default"}}});
  ASSERT_EQ(r.first, 201) << r.second.dump();
  ASSERT_EQ(r.second["tasks"].size(), 2u);
  EXPECT_EQ(r.second["tasks"][0]["scene"], "test-scene");
  EXPECT_EQ(r.second["tasks"][1]["scene"], "kitchen-cup-past-laptop");
  EXPECT_EQ(r.second["tasks"][0]["candidates"], 4);
  // The stored scene is the one given: the task's scene JSON reads back to the same name.
  const auto task = server.call("GET", "/api/sessions/" + r.second["id"].get<std::string>() + "/tasks/0").second;
  EXPECT_EQ(task["scene_json"]["name"], "test-scene");
  // What a browser needs to draw the robot: the off-chain joints' values and the base pose.
  EXPECT_TRUE(task["locked_joints"].contains("torso_lift_joint")) << task["locked_joints"].dump();
  EXPECT_EQ(task["base_pose"]["position"].size(), 3u);
  EXPECT_EQ(task["joint_names"].size(), 7u);
  EXPECT_EQ(server.store().count("candidates"), 2);
}

TEST(ServerApi, MeshesOfAUrdfFileAreServed) {
  testing::TempDir dir;
  // The built-in PR2 written to a file, with two visual meshes: one by package URI, one by a
  // path relative to the URDF.
  std::string urdf(*embedded_resource("robots/pr2.urdf"));
  const std::string link = "<link name=\"base_link\">";
  const auto at = urdf.find(link);
  ASSERT_NE(at, std::string::npos);
  urdf.insert(at + link.size(),
              "<visual><geometry><mesh filename=\"package://shells/meshes/base.stl\"/></geometry></visual>"
              "<visual><geometry><mesh filename=\"meshes/deck.stl\"/></geometry></visual>");
  const auto urdf_path = dir.write("robot/pr2-with-meshes.urdf", urdf);
  dir.write("robot/shells/meshes/base.stl", "solid base\nendsolid base\n");
  dir.write("robot/meshes/deck.stl", "solid deck\nendsolid deck\n");
  json scene = testing::minimal_scene();
  scene["robot"] = {{"model", urdf_path.string()},
                    {"arm", "right"},
                    {"chain", {{"base", "torso_lift_link"}, {"tip", "r_gripper_tool_frame"}}},
                    {"locked_joints", {{"torso_lift_joint", 0.2}, {"l_shoulder_pan_joint", 0.06024},
                                       {"l_shoulder_lift_joint", 1.248526}, {"l_upper_arm_roll_joint", 1.78907},
                                       {"l_elbow_flex_joint", -1.683386}, {"l_forearm_roll_joint", -1.7343417},
                                       {"l_wrist_flex_joint", -0.0962141}, {"l_wrist_roll_joint", -0.0864407}}},
                    {"start", {-0.898, -0.46, -2.265, -1.877, 2.783, -0.96, -0.591}}};
  Running server(dir.path() / "meshes.db", "", {}, [&](ServiceOptions& o) { o.scene_directories = {dir.path()}; });
  auto r = server.post("/api/sessions", {{"user", "gina"}, {"candidates", 4}, {"tasks", {{{"scene", scene}}}}});
  ASSERT_EQ(r.first, 201) << r.second.dump();
  const std::string id = r.second["id"];
  auto served = server.client().Get(("/api/sessions/" + id + "/robot.urdf").c_str());
  ASSERT_TRUE(served);
  ASSERT_EQ(served->status, 200);
  // The relative path is rewritten to the files route; the package URI is left for the
  // meshes route.
  EXPECT_NE(served->body.find("filename=\"files/meshes/deck.stl\""), std::string::npos);
  EXPECT_NE(served->body.find("filename=\"package://shells/meshes/base.stl\""), std::string::npos);
  auto deck = server.client().Get(("/api/sessions/" + id + "/files/meshes/deck.stl").c_str());
  ASSERT_TRUE(deck);
  EXPECT_EQ(deck->status, 200);
  EXPECT_EQ(deck->body, "solid deck\nendsolid deck\n");
  EXPECT_EQ(deck->get_header_value("Content-Type"), "model/stl");
  auto base = server.client().Get(("/api/sessions/" + id + "/meshes/shells/meshes/base.stl").c_str());
  ASSERT_TRUE(base);
  EXPECT_EQ(base->status, 200);
  EXPECT_EQ(base->body, "solid base\nendsolid base\n");
  // Only files the URDF names, and no way out of its folder.
  expect_error(server.call("GET", "/api/sessions/" + id + "/files/meshes/other.stl"), 404, "path");
  expect_error(server.call("GET", "/api/sessions/" + id + "/files/../meshes.db"), 400, "path");
  expect_error(server.call("GET", "/api/sessions/" + id + "/meshes/shells/../base.stl"), 400, "path");
}

/// An ASCII STL of a box centred on the origin with full edge lengths (x, y, z).
std::string box_stl(const std::string& name, double x, double y, double z) {
  const double h[3] = {x / 2, y / 2, z / 2};
  auto corner = [&](int i) {
    return std::to_string((i & 1 ? 1 : -1) * h[0]) + " " + std::to_string((i & 2 ? 1 : -1) * h[1]) + " " +
           std::to_string((i & 4 ? 1 : -1) * h[2]);
  };
  // Two triangles per face, corners numbered by their bits (x: 1, y: 2, z: 4).
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::string text = "solid " + name + "\n";
  for (const auto& f : faces)
    for (const auto& tri : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      text += "facet normal 0 0 0\nouter loop\n";
      for (int c : tri) text += "vertex " + corner(c) + "\n";
      text += "endloop\nendfacet\n";
    }
  return text + "endsolid " + name + "\n";
}

TEST(ServerApi, SceneMeshesAreServed) {
  testing::TempDir dir;
  // A scene with two mesh objects (STL and OBJ) and a carried object given as a mesh.
  const std::string bowl = box_stl("bowl", 0.12, 0.12, 0.06), cup = box_stl("cup", 0.08, 0.08, 0.12);
  const std::string coaster =
      "o coaster\nv -0.05 -0.05 0\nv 0.05 -0.05 0\nv 0.05 0.05 0\nv -0.05 0.05 0\nv 0 0 0.01\n"
      "f 1 3 2\nf 1 4 3\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";
  const auto bowl_path = dir.write("scene/meshes/bowl.stl", bowl);
  const auto cup_path = dir.write("scene/meshes/cup.STL", cup);
  const auto coaster_path = dir.write("scene/meshes/coaster.obj", coaster);
  json scene = testing::minimal_scene();
  scene["objects"].push_back({{"name", "bowl"},
                              {"shape", {{"type", "mesh"}, {"file", bowl_path.string()}, {"scale", {1.5, 1, 1}}}},
                              {"pose", {{"position", {1.1, 0.5, 0.781}}}},
                              {"attributes", {"fragile"}}});
  scene["objects"].push_back({{"name", "coaster"},
                              {"shape", {{"type", "mesh"}, {"file", "file://" + coaster_path.string()}}},
                              {"pose", {{"position", {1.1, -0.5, 0.751}}}}});
  scene["manipulated"]["shape"] = {{"type", "mesh"}, {"file", cup_path.string()}};
  Running server(dir.path() / "scene-meshes.db", "", {}, [&](ServiceOptions& o) { o.scene_directories = {dir.path()}; });
  auto r = server.post("/api/sessions", {{"user", "hana"}, {"candidates", 4}, {"tasks", {{{"scene", scene}}}}});
  ASSERT_EQ(r.first, 201) << r.second.dump();
  const std::string id = r.second["id"];
  const std::string base = "/api/sessions/" + id + "/tasks/0/meshes/";

  // The task document says where each mesh is; objects of other shapes are not listed.
  const auto task = server.call("GET", "/api/sessions/" + id + "/tasks/0");
  ASSERT_EQ(task.first, 200);
  EXPECT_EQ(task.second["scene_meshes"], (json{{"bowl", {{"url", base + "2"}, {"format", "stl"}}},
                                               {"coaster", {{"url", base + "3"}, {"format", "obj"}}},
                                               {"cup", {{"url", base + "manipulated"}, {"format", "stl"}}}}));
  EXPECT_EQ(task.second["scene_json"]["objects"][2]["shape"]["scale"], (json{1.5, 1.0, 1.0}));

  // Each route answers the bytes of the file the scene names.
  const std::vector<std::tuple<std::string, std::string, std::string>> files = {
      {"2", bowl, "model/stl"}, {"3", coaster, "model/obj"}, {"manipulated", cup, "model/stl"}};
  for (const auto& [key, bytes, type] : files) {
    auto got = server.client().Get((base + key).c_str());
    ASSERT_TRUE(got);
    EXPECT_EQ(got->status, 200) << key << ": " << got->body;
    EXPECT_EQ(got->body, bytes) << key;
    EXPECT_EQ(got->get_header_value("Content-Type"), type) << key;
  }

  // Objects that are not meshes, keys that name no object, unknown sessions and tasks.
  auto r0 = server.call("GET", base + "0");
  expect_error(r0, 404, "object");
  EXPECT_NE(r0.second["error"]["message"].get<std::string>().find("table"), std::string::npos) << r0.second.dump();
  EXPECT_NE(r0.second["error"]["message"].get<std::string>().find("is a box, not a mesh"), std::string::npos);
  expect_error(server.call("GET", base + "1"), 404, "object");  // the laptop, a box
  for (const std::string key : {"4", "99999999", "-1", "bowl", "..", "%2e%2e"})
    expect_error(server.call("GET", base + key), 404, "object");
  expect_error(server.call("GET", base + "../../../scene-meshes.db"), 404);
  expect_error(server.call("GET", "/api/sessions/s99/tasks/0/meshes/2"), 404, "session");
  expect_error(server.call("GET", "/api/sessions/" + id + "/tasks/1/meshes/2"), 404, "task");
  expect_error(server.call("POST", base + "2", "{}"), 405);

  // A mesh file removed after the session was created.
  std::filesystem::remove(coaster_path);
  expect_error(server.call("GET", base + "3"), 404, "object");
  const auto routes = server.call("GET", "/api").second["routes"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(routes.begin(), routes.end(), "GET /api/sessions/{id}/tasks/{t}/meshes/{object}"), routes.end());
}

TEST(ServerApi, BadInputIsAJsonErrorAndStoresNothing) {
  testing::TempDir dir;
  Running server(dir.path() / "bad.db");
  const std::string id = create_default(server);
  const json ranked = ranking(server, id);
  const std::string base = ranked.front()["id"];
  const json trajectory = server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/" + base).second;
  std::vector<double> q = trajectory["waypoints"][10]["q"];
  const auto before = counts(server.store());
  const std::string rerank = "/api/sessions/" + id + "/tasks/0/rerank", waypoint = "/api/sessions/" + id + "/tasks/0/waypoint";

  expect_error(server.call("POST", rerank, "{\"chosen\": "), 400);
  expect_error(server.call("POST", rerank, "[1, 2]"), 400);
  expect_error(server.post(rerank, {{"chosen", 5}}), 400, "chosen");
  expect_error(server.post(rerank, {{"chosen", base}, {"extra", 1}}), 400, "extra");
  expect_error(server.post(rerank, {{"chosen", "nope"}}), 404, "chosen");
  expect_error(server.post(rerank, {{"chosen", base}}), 422, "chosen");  // already the top
  expect_error(server.post("/api/sessions/s99/tasks/0/rerank", {{"chosen", base}}), 404, "session");
  expect_error(server.post("/api/sessions/" + id + "/tasks/7/rerank", {{"chosen", base}}), 404, "task");
  expect_error(server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/nope"), 404, "trajectory");
  expect_error(server.post(waypoint, {{"trajectory", "nope"}, {"index", 3}, {"q", q}}), 404, "trajectory");
  for (int index : {0, 49, 1000, -1})
    expect_error(server.post(waypoint, {{"trajectory", base}, {"index", index}, {"q", q}}), 400, "index");
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 2.5}, {"q", q}}), 400, "index");
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 3}}), 400, "q");
  // NaN is not JSON; as a string or a huge number it is a wrong value of "q".
  std::string nan_body = "{\"trajectory\": \"" + base + "\", \"index\": 3, \"q\": [NaN, 0, 0, 0, 0, 0, 0]}";
  expect_error(server.call("POST", waypoint, nan_body), 400);
  std::string inf_body = "{\"trajectory\": \"" + base + "\", \"index\": 3, \"q\": [1e999, 0, 0, 0, 0, 0, 0]}";
  expect_error(server.call("POST", waypoint, inf_body), 400);
  std::vector<double> wrong = q;
  wrong.pop_back();
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 3}, {"q", wrong}}), 400, "q");
  std::vector<double> out_of_limits = q;
  out_of_limits[3] = 50.0;
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 3}, {"q", out_of_limits}}), 400, "q[3]");
  // An unreachable tool pose.
  const json far = {{"position", {5.0, 5.0, 5.0}}, {"orientation", {0, 0, 0, 1}}};
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 3}, {"tool", far}}), 422, "tool");
  expect_error(server.post(waypoint, {{"trajectory", base}, {"index", 3}, {"tool", {{"position", {0, 0}}}}}), 400);
  // A configuration within the limits but in collision: the re-plan fails and says why.
  {
    const Scene scene = default_scene();
    const RobotModel robot = RobotModel::load(scene.robot, scene.source, {});
    const CollisionWorld world(scene, robot);
    auto workspace = world.make_workspace();
    Rng rng(7);
    Eigen::VectorXd bad;
    for (int i = 0; i < 1000 && bad.size() == 0; ++i) {
      const Eigen::VectorXd candidate = robot.random_configuration(rng);
      if (!world.is_valid(candidate, workspace)) bad = candidate;
    }
    ASSERT_GT(bad.size(), 0);
    const auto r = server.post(waypoint, {{"trajectory", base},
                                          {"index", 10},
                                          {"q", std::vector<double>(bad.data(), bad.data() + bad.size())}});
    expect_error(r, 422, "q");
    EXPECT_NE(r.second["error"]["message"].get<std::string>().find("re-planning"), std::string::npos);
  }
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 6}}), 400, "score");
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", "4"}}), 400, "score");
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/cross", {{"rater", "bob"}, {"score", 3}}), 409, "task");
  expect_error(server.post("/api/sessions", {{"user", ""}}), 400, "user");
  expect_error(server.post("/api/sessions", {{"scene", "no-such-scene"}}), 404, "scene");
  expect_error(server.post("/api/sessions", {{"candidates", 100000}}), 400, "candidates");
  expect_error(server.post("/api/sessions", {{"suite", "grocery"}, {"tasks", {"no-such-task"}}}), 404, "tasks[0].task");
  expect_error(server.post("/api/sessions", {{"scene", {{"name", "x"}}}}), 400);
  // Errors inside an inline scene name the request's field down to the scene's own.
  {
    json scene = testing::minimal_scene();
    scene["objects"][0]["pose"]["position"] = {1, 2};
    expect_error(server.post("/api/sessions", {{"tasks", {"default", {{"scene", scene}}}}}), 400,
                 "tasks[1].scene.objects[0].pose.position");
    expect_error(server.post("/api/sessions", {{"scene", scene}}), 400, "scene.objects[0].pose.position");
    expect_error(server.post("/api/sessions", {{"scene", 5}}), 400, "scene");
    expect_error(server.post("/api/sessions", {{"tasks", {{{"scene", 5}}}}}), 400, "tasks[0].scene");
  }
  // Keys that would silently override each other.
  expect_error(server.post("/api/sessions", {{"scene", "default"}, {"tasks", {"default"}}}), 400, "scene");
  expect_error(server.post("/api/sessions", {{"scene", "default"}, {"suite", "grocery"}}), 400, "scene");
  // A key twice in one object, as in files.
  expect_error(server.call("POST", rerank, "{\"chosen\": \"" + base + "\", \"chosen\": \"x\"}"), 400, "chosen");
  // Integers are read exactly: 2^53 + 1 is out of the seed's range, not rounded into it.
  expect_error(server.call("POST", "/api/sessions", "{\"seed\": 9007199254740993}"), 400, "seed");
  // At most 100 characters, not bytes: 60 accented letters (120 bytes) are a valid name.
  std::string long_name;
  for (int i = 0; i < 101; ++i) long_name += "\u00e9";
  expect_error(server.post("/api/sessions", {{"user", long_name}}), 400, "user");
  // The root of a body is no field: the error names none.
  {
    const auto r = server.call("POST", rerank, "[1, 2]");
    expect_error(r, 400);
    EXPECT_FALSE(r.second["error"].contains("field")) << r.second.dump();
  }
  // An unknown task action is an unknown route, whatever the method.
  expect_error(server.call("GET", "/api/sessions/" + id + "/tasks/0/nope"), 404);
  expect_error(server.call("POST", "/api/sessions/" + id + "/tasks/0/nope", "[]"), 404);
  expect_error(server.call("POST", "/api/sessions/" + id + "/undo"), 409);  // nothing to undo
  expect_error(server.call("GET", "/api/nowhere"), 404);
  expect_error(server.call("GET", "/nowhere"), 404);
  expect_error(server.call("DELETE", "/api/sessions/" + id + "/tasks/0"), 405);  // DELETE of a session is a route
  // A body over the limit.
  const std::string huge = "{\"chosen\": \"" + std::string(kMaxRequestBytes + 10, 'x') + "\"}";
  expect_error(server.call("POST", rerank, huge), 413);

  EXPECT_EQ(counts(server.store()), before);
  EXPECT_EQ(server.call("GET", "/api").first, 200);  // still serving
  EXPECT_EQ(server.post(rerank, {{"chosen", ranked.back()["id"]}}).first, 200);
  const auto accented = server.post("/api/sessions", {{"user", long_name.substr(0, 120)}, {"candidates", 2}});
  EXPECT_EQ(accented.first, 201) << accented.second.dump();
}

TEST(ServerApi, AccessTokenGuardsEveryApiRouteAndNothingElse) {
  EXPECT_EQ(access_token_problem("lab-2026_a.b~c"), "");
  EXPECT_NE(access_token_problem("short"), "");
  EXPECT_NE(access_token_problem("has space in it"), "");
  EXPECT_NE(access_token_problem("percent%20sign"), "");
  {
    testing::TempDir dir;
    SqliteStore store(dir.path() / "bad.db");
    Service service(store);
    HttpServerOptions http;
    http.access_token = "bad token";
    EXPECT_THROW(HttpServer(service, http), std::invalid_argument);
  }

  testing::TempDir dir;
  const std::string token = "s3cret-Token_1";
  Running server(dir.path() / "token.db", token);
  httplib::Client& client = server.client();
  const auto created = server.service().create_session({{"user", "tok"}, {"scene", "default"}, {"candidates", 6}});
  const std::string tasks = "/api/sessions/" + created.at("id").get<std::string>() + "/tasks/0";

  auto denied = [&](const httplib::Result& r, const std::string& what) {
    ASSERT_TRUE(r) << what;
    EXPECT_EQ(r->status, 401) << what;
    EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"coactive\"") << what;
    const json body = json::parse(r->body, nullptr, false);
    ASSERT_FALSE(body.is_discarded()) << what;
    EXPECT_EQ(body["error"]["status"], 401) << what;
    EXPECT_EQ(body["error"]["field"], "Authorization") << what;
  };
  const std::size_t events_before = server.store().count("events");
  denied(client.Get("/api/sessions"), "no token");
  denied(client.Get("/api"), "no token, the route list");
  denied(client.Get("/api/sessions", {{"Authorization", "Bearer s3cret-Token_2"}}), "a wrong token");
  denied(client.Get("/api/sessions", {{"Authorization", "Bearer s3cret-Token_1x"}}), "a longer token");
  denied(client.Get("/api/sessions", {{"Authorization", "s3cret-Token_1"}}), "the token without 'Bearer '");
  denied(client.Get("/api/sessions?token=s3cret-token_1"), "a token of another case");
  denied(client.Post((tasks + "/rerank").c_str(), json{{"chosen", "c01"}}.dump(), "application/json"), "feedback without it");
  EXPECT_EQ(server.store().count("events"), events_before) << "a refused request stored nothing";

  const httplib::Headers bearer = {{"Authorization", "Bearer " + token}};
  auto lower = client.Get("/api/sessions", {{"Authorization", "bearer " + token}});
  ASSERT_TRUE(lower);
  EXPECT_EQ(lower->status, 200) << "the scheme's case does not matter";
  auto listed = client.Get("/api/sessions", bearer);
  ASSERT_TRUE(listed);
  EXPECT_EQ(listed->status, 200);
  EXPECT_EQ(json::parse(listed->body)["sessions"].size(), 1u);
  // The query parameter works too, and is not passed on as one of the route's parameters.
  auto task = client.Get((tasks + "?trajectories=1&token=" + token).c_str());
  ASSERT_TRUE(task);
  ASSERT_EQ(task->status, 200) << task->body;
  EXPECT_EQ(json::parse(task->body)["trajectories"].size(), 6u);
  auto feedback = client.Post((tasks + "/rerank").c_str(), bearer, json{{"chosen", "c01"}}.dump(), "application/json");
  ASSERT_TRUE(feedback);
  EXPECT_EQ(feedback->status, 200) << feedback->body;
  EXPECT_EQ(server.store().count("events"), events_before + 1);
  // The page and its files are public: they hold no data.
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
}

TEST(ServerApi, ASessionThatCannotBeRestoredIsKeptAsideAndTheOthersServe) {
  testing::TempDir dir;
  const auto mesh = dir.write("meshes/bowl.stl", box_stl("bowl", 0.12, 0.12, 0.06));
  json scene = testing::minimal_scene();
  scene["objects"].push_back({{"name", "bowl"},
                              {"shape", {{"type", "mesh"}, {"file", mesh.string()}}},
                              {"pose", {{"position", {1.1, 0.5, 0.781}}}}});
  const auto db = dir.path() / "restore.db";
  std::string with_mesh, plain;
  json ranking_before;
  {
    Running server(db, "", {}, [&](ServiceOptions& o) { o.scene_directories = {dir.path()}; });
    auto r = server.post("/api/sessions", {{"user", "mia"}, {"candidates", 4}, {"scene", scene}});
    ASSERT_EQ(r.first, 201) << r.second.dump();
    with_mesh = r.second["id"];
    plain = create_default(server, "noa");
    ranking_before = ranking(server, with_mesh);
  }
  const auto moved = dir.path() / "elsewhere.stl";
  std::filesystem::rename(mesh, moved);
  {
    // By default sessions are rebuilt on their first request: the broken one is listed as
    // stored until a request finds it cannot be rebuilt (503), then as unavailable.
    Running server(db);
    EXPECT_EQ(server.service().session_count(), 2u);
    EXPECT_EQ(server.service().loaded_session_count(), 0u);
    EXPECT_TRUE(server.service().unavailable_sessions().empty());
    json list = server.call("GET", "/api/sessions").second["sessions"];
    ASSERT_EQ(list.size(), 2u);
    EXPECT_FALSE(list[0].contains("unavailable"));
    EXPECT_EQ(list[0]["events"], 0);
    expect_error(server.call("GET", "/api/sessions/" + with_mesh), 503, "session");
    ASSERT_EQ(server.service().unavailable_sessions().size(), 1u);
    list = server.call("GET", "/api/sessions").second["sessions"];
    EXPECT_TRUE(list[0].contains("unavailable"));
    EXPECT_EQ(server.call("GET", "/api/sessions/" + plain).first, 200);
    EXPECT_EQ(server.service().loaded_session_count(), 1u);
  }
  {
    Running server(db, "", {}, [](ServiceOptions& o) { o.rebuild_sessions_at_start = true; });
    EXPECT_EQ(server.service().session_count(), 2u);
    const auto unavailable = server.service().unavailable_sessions();
    ASSERT_EQ(unavailable.size(), 1u);
    EXPECT_EQ(unavailable.begin()->first, with_mesh);
    EXPECT_NE(unavailable.begin()->second.find("bowl.stl"), std::string::npos) << unavailable.begin()->second;
    const auto r = server.call("GET", "/api/sessions/" + with_mesh);
    expect_error(r, 503, "session");
    EXPECT_NE(r.second["error"]["message"].get<std::string>().find(with_mesh), std::string::npos);
    expect_error(server.post("/api/sessions/" + with_mesh + "/tasks/0/rerank", {{"chosen", "c01"}}), 503, "session");
    const json list = server.call("GET", "/api/sessions").second["sessions"];
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[0]["id"], with_mesh);
    EXPECT_EQ(list[0]["user"], "mia");
    EXPECT_TRUE(list[0].contains("unavailable"));
    EXPECT_EQ(list[1]["id"], plain);
    EXPECT_FALSE(list[1].contains("unavailable"));
    EXPECT_EQ(server.call("GET", "/api/sessions/" + plain).first, 200);
    // A new session takes a fresh id, never the unavailable one's.
    const std::string fresh = create_default(server, "ola");
    EXPECT_NE(fresh, with_mesh);
    EXPECT_NE(fresh, plain);
  }
  // Once the file is back, the session is restored as it was.
  std::filesystem::rename(moved, mesh);
  {
    Running server(db);
    EXPECT_TRUE(server.service().unavailable_sessions().empty());
    EXPECT_EQ(ranking(server, with_mesh), ranking_before);
    EXPECT_EQ(server.call("GET", "/api/sessions").second["sessions"].size(), 3u);
  }
}

TEST(ServerApi, ASessionStartsFromASavedModel) {
  testing::TempDir dir;
  const auto db = dir.path() / "pretrained.db";
  json exported, ranked_by_a;
  std::string a, b;
  {
    Running server(db);
    a = create_default(server, "ana");
    const json first = ranking(server, a);
    ASSERT_EQ(server.post("/api/sessions/" + a + "/tasks/0/rerank", {{"chosen", first.back()["id"]}}).first, 200);
    ASSERT_EQ(server.post("/api/sessions/" + a + "/tasks/0/rerank", {{"chosen", ranking(server, a).back()["id"]}}).first, 200);
    ranked_by_a = ranking(server, a);
    auto file = server.client().Get(("/api/sessions/" + a + "/model/export").c_str());
    ASSERT_TRUE(file);
    ASSERT_EQ(file->status, 200);
    exported = json::parse(file->body);

    // Bad models are refused before anything is sampled or stored.
    const auto before = counts(server.store());
    json wrong = exported;
    wrong["learner"] = "mmp-online";
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", wrong}}), 400, "model.learner");
    wrong = exported;
    wrong["parameters"]["w"].erase(0);
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", wrong}}), 400, "model.parameters.w");
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", 5}}), 400, "model");
    // Weights whose scores overflow: refused once the candidates' features are known.
    wrong = exported;
    for (auto& w : wrong["parameters"]["w"]) w = 1e308;
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", wrong}}), 400, "model");
    // A model whose features are not the task's (another attribute vocabulary, say).
    wrong = exported;
    wrong["scaling"]["names"][0] = "not-a-feature";
    const auto other = server.post("/api/sessions", {{"scene", "default"}, {"model", wrong}});
    expect_error(other, 400);
    EXPECT_EQ(other.second["error"].value("field", "").rfind("model.scaling", 0), 0u) << other.second.dump();
    EXPECT_EQ(counts(server.store()), before);

    // The same scene and seed give the same candidates: a session started from a's model ranks
    // them as a does now, and has learned nothing itself yet.
    const auto r = server.post("/api/sessions", {{"user", "ben"}, {"scene", "default"}, {"candidates", 10}, {"model", exported}});
    ASSERT_EQ(r.first, 201) << r.second.dump();
    b = r.second["id"];
    EXPECT_EQ(r.second["started_from_model"], true);
    EXPECT_EQ(r.second["model_version"], 0);
    EXPECT_EQ(ranking(server, b), ranked_by_a);
    const json model = server.call("GET", "/api/sessions/" + b + "/model").second["model"];
    EXPECT_EQ(model["parameters"]["w"], exported["parameters"]["w"]);
    EXPECT_EQ(model["scaling"], exported["scaling"]);
    // It learns on from there, and undo goes back to the saved model, not to w = 0.
    ASSERT_EQ(server.post("/api/sessions/" + b + "/tasks/0/rerank", {{"chosen", ranked_by_a.back()["id"]}}).first, 200);
    EXPECT_NE(ranking(server, b), ranked_by_a);
    ASSERT_EQ(server.call("POST", "/api/sessions/" + b + "/undo").first, 200);
    EXPECT_EQ(ranking(server, b), ranked_by_a);
    ASSERT_EQ(server.post("/api/sessions/" + b + "/tasks/0/rerank", {{"chosen", ranked_by_a.back()["id"]}}).first, 200);
  }
  // A restart restores the starting model with the session.
  Running server(db);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + b).second["started_from_model"], true);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + b + "/replay").second["equal"], true);
  ASSERT_EQ(server.call("POST", "/api/sessions/" + b + "/undo").first, 200);
  EXPECT_EQ(ranking(server, b), ranked_by_a);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + a).second["started_from_model"], false);
}

TEST(ServerApi, RestartResumesEverySessionExactly) {
  testing::TempDir dir;
  const auto db = dir.path() / "resume.db";
  json session_before, ranking_before, ranking_second;
  std::string id, second;
  {
    Running server(db);
    id = create_default(server);
    second = create_default(server, "dave", 2);
    for (int i = 0; i < 3; ++i) {
      const std::string chosen = ranking(server, id).back()["id"];
      ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}}).first, 200);
    }
    const std::string base = ranking(server, id).front()["id"];
    const json trajectory = server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/" + base).second;
    std::vector<double> q = trajectory["waypoints"][30]["q"];
    q[1] += 0.01;
    ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/waypoint", {{"trajectory", base}, {"index", 30}, {"q", q}}).first, 200);
    const std::string chosen = ranking(server, id).back()["id"];
    ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}}).first, 200);
    ASSERT_EQ(server.call("POST", "/api/sessions/" + id + "/undo").first, 200);
    session_before = server.call("GET", "/api/sessions/" + id).second;
    ranking_before = ranking(server, id);
    ranking_second = ranking(server, second);
  }
  Running server(db);
  EXPECT_EQ(server.service().session_count(), 2u);
  EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second, session_before);
  EXPECT_EQ(ranking(server, id), ranking_before);  // ids and scores, bit for bit
  EXPECT_EQ(ranking(server, second), ranking_second);
  EXPECT_EQ(session_before["model_version"], 4);
  EXPECT_EQ(ranking_before.size(), 11u);
  // A new session gets an id of its own.
  const std::string third = create_default(server, "erin");
  EXPECT_NE(third, id);
  EXPECT_NE(third, second);
}

TEST(ServerApi, ModelEqualsReplayOfTheEventLogAfterEveryEvent) {
  testing::TempDir dir;
  // A checkpoint of the model every second event: the replay check compares the live model
  // with the replay of the whole log, and the last checkpoint with the replay up to it.
  Running server(dir.path() / "replay.db", "", {}, [](ServiceOptions& o) { o.model_snapshot_interval = 2; });
  const std::string id = create_default(server);
  auto check = [&] {
    const auto r = server.call("GET", "/api/sessions/" + id + "/replay");
    ASSERT_EQ(r.first, 200);
    EXPECT_EQ(r.second["equal"], true) << r.second.dump();
    EXPECT_EQ(r.second["stored_after_event"].get<std::int64_t>(),
              server.store().models(id).back().seq) << r.second.dump();
    const auto model = server.call("GET", "/api/sessions/" + id + "/model").second;
    EXPECT_EQ(r.second["model"]["w"], model["model"]["parameters"]["w"]);
  };
  check();
  for (int i = 0; i < 6; ++i) {
    if (i == 3 || i == 5) {
      ASSERT_EQ(server.call("POST", "/api/sessions/" + id + "/undo").first, 200);
    } else {
      const std::string chosen = ranking(server, id).back()["id"];
      ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}}).first, 200);
    }
    check();
  }
  // The initial model and one checkpoint per two events.
  EXPECT_EQ(server.store().models(id).size(), 1 + server.store().events(id).size() / 2);
}

/// The id of the first session a server lists (its default session).
std::string first_session_id(httplib::Client& client) {
  auto list = client.Get("/api/sessions");
  if (!list || list->status != 200) return "";
  return json::parse(list->body)["sessions"][0]["id"];
}

TEST(ServerCli, ServesASceneFileWhoseRobotSitsBesideIt) {
  // A scene file naming its URDF by a relative path, in a folder of its own: serve reads it
  // as run does, and the browser gets the robot's files from beside the URDF.
  testing::TempDir dir;
  nlohmann::json scene = scene_to_json(builtin_scene("baxter-checkout"));
  scene["name"] = "my-checkout";
  const std::string urdf(*embedded_resource("robots/baxter.urdf"));
  dir.write("task/robot/baxter.urdf", urdf);
  scene["robot"]["model"] = "robot/baxter.urdf";
  dir.write("task/scene.json", scene.dump());
  const auto [pid, port] = start_cli_server(dir.path() / "s.db", (dir.path() / "task" / "scene.json").string());
  const StopOnExit stop{pid};
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  const std::string id = first_session_id(client);
  auto r = client.Get(("/api/sessions/" + id + "/tasks/0").c_str());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(json::parse(r->body)["scene"], "my-checkout");
}

TEST(ServerCli, ServesAPandaSceneFromItsUrdfAndSrdf) {
  testing::TempDir dir;
  nlohmann::json scene = scene_to_json(builtin_scene("panda-kitchen"));
  dir.write("task/panda.urdf", std::string(*embedded_resource("robots/panda.urdf")));
  dir.write("task/panda.srdf", std::string(*embedded_resource("robots/panda.srdf")));
  scene["robot"]["model"] = "panda.urdf";
  scene["robot"]["srdf"] = "panda.srdf";
  dir.write("task/scene.json", scene.dump());
  const auto [pid, port] = start_cli_server(dir.path() / "s.db", (dir.path() / "task" / "scene.json").string());
  const StopOnExit stop{pid};
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  const std::string id = first_session_id(client);
  auto r = client.Get(("/api/sessions/" + id + "/tasks/0").c_str());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json task = json::parse(r->body);
  EXPECT_EQ(task["joint_names"].size(), 7u);
  EXPECT_EQ(task["scene_json"]["robot"]["start"], "ready");
  auto urdf = client.Get(("/api/sessions/" + id + "/robot.urdf").c_str());
  ASSERT_TRUE(urdf);
  EXPECT_EQ(urdf->status, 200);
  EXPECT_NE(urdf->body.find("<robot name=\"panda\">"), std::string::npos);
}

TEST(ServerCrash, SigkillMidStreamLosesNoAcknowledgedEvent) {
  testing::TempDir dir;
  const auto db = dir.path() / "crash.db";
  auto [pid, port] = start_cli_server(db);
  ASSERT_GT(port, 0);
  std::string id;
  {
    httplib::Client client("127.0.0.1", port);
    auto list = client.Get("/api/sessions");
    ASSERT_TRUE(list);
    id = json::parse(list->body)["sessions"][0]["id"];
  }
  std::vector<std::pair<std::int64_t, std::string>> acknowledged;  // seq, chosen
  std::atomic<std::size_t> acked{0};
  std::atomic<bool> ended{false};
  std::thread stream([&, port = port] {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(10, 0);
    struct End {
      std::atomic<bool>& ended;
      ~End() { ended = true; }
    } end{ended};
    auto r = client.Get(("/api/sessions/" + id + "/tasks/0/ranking").c_str());
    if (!r || r->status != 200) return;
    std::string chosen = json::parse(r->body)["ranking"].back()["id"];
    for (int i = 0; i < 100000; ++i) {
      auto answer = client.Post(("/api/sessions/" + id + "/tasks/0/rerank").c_str(), json{{"chosen", chosen}}.dump(), "application/json");
      if (!answer || answer->status != 200) return;  // the server is gone
      const json body = json::parse(answer->body);
      acknowledged.emplace_back(body["event"].get<std::int64_t>(), chosen);
      ++acked;
      chosen = body["ranking"].back()["id"];
    }
  });
  while (acked < 25 && !ended) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  stream.join();
  EXPECT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(acknowledged.size(), 25u);

  // Every acknowledged event is in the database, as acknowledged.
  {
    SqliteStore store(db);
    const auto events = store.events(id);
    std::map<std::int64_t, std::string> stored;
    for (const EventRecord& e : events) stored[e.seq] = e.chosen;
    for (const auto& [seq, chosen] : acknowledged) {
      ASSERT_TRUE(stored.count(seq)) << "event " << seq << " was acknowledged but is not stored";
      EXPECT_EQ(stored[seq], chosen);
    }
    EXPECT_LE(acknowledged.size(), events.size());
    EXPECT_LE(events.size(), acknowledged.size() + 1);  // at most the one in flight
  }
  // The restarted server resumes the session with all of them, and its model is the replay.
  auto [pid2, port2] = start_cli_server(db);
  ASSERT_GT(port2, 0);
  httplib::Client client("127.0.0.1", port2);
  auto r = client.Get(("/api/sessions/" + id).c_str());
  ASSERT_TRUE(r);
  EXPECT_GE(json::parse(r->body)["events"].get<std::size_t>(), acknowledged.size());
  r = client.Get(("/api/sessions/" + id + "/replay").c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(json::parse(r->body)["equal"], true);
  kill(pid2, SIGTERM);
  waitpid(pid2, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace coactive

namespace coactive {
namespace {

/// A raw TCP connection to the loopback server: what a browser, an attacker or a slow client
/// sends, byte for byte.
class RawConnection {
 public:
  explicit RawConnection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
    timeval timeout{20, 0};  // a bound for a test that goes wrong, not a measurement
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  }
  ~RawConnection() { ::close(fd_); }
  bool connected() const { return connected_; }
  bool send(const std::string& text) { return ::send(fd_, text.data(), text.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(text.size()); }
  /// Everything the server sends until it closes the connection (or the 20 s bound).
  std::string receive_all() {
    std::string out;
    char buffer[4096];
    ssize_t n;
    while ((n = ::recv(fd_, buffer, sizeof(buffer), 0)) > 0) out.append(buffer, static_cast<std::size_t>(n));
    return out;
  }
  /// True when the server has sent something or closed the connection.
  bool readable() {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }
  /// True once the server has closed the connection: a read returns 0 (its FIN) or fails
  /// (its reset, when it closed with our bytes unread), rather than having nothing yet.
  bool closed_by_server() {
    char byte;
    const ssize_t n = ::recv(fd_, &byte, 1, MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

int status_of(const std::string& response) {
  return response.size() > 12 && response.rfind("HTTP/1.1 ", 0) == 0 ? std::stoi(response.substr(9, 3)) : -1;
}

TEST(ServerApi, AnswersAreGzippedWhenAcceptedAndNeverBrotli) {
  // The HTTP library would compress with brotli at its slowest quality (a second for the
  // interface's script); the server gzips JSON and scripts itself, and text (pages, style
  // sheets, CSV) is gzipped by the library once the request's br is taken out.
  testing::TempDir dir;
  const auto web = dir.path() / "web";
  std::filesystem::create_directories(web);
  std::string script;
  for (int i = 0; i < 400; ++i) script += "export const value" + std::to_string(i) + " = " + std::to_string(i * 7) + ";\n";
  std::ofstream(web / "app.js") << script;
  std::ofstream(web / "index.html") << "<!doctype html><title>t</title>";
  Running server(dir.path() / "gzip.db", "", [&](HttpServerOptions& o) { o.web_dir = web; });
  httplib::Client raw("127.0.0.1", server.port());
  raw.set_decompress(false);
  httplib::Client plain("127.0.0.1", server.port());
  const auto identity = raw.Get("/api/scenes", httplib::Headers{{"Accept-Encoding", "identity"}});
  ASSERT_TRUE(identity);
  EXPECT_FALSE(identity->has_header("Content-Encoding"));
  EXPECT_EQ(identity->get_header_value("Content-Type"), "application/json; charset=utf-8");
  const auto zipped = raw.Get("/api/scenes", httplib::Headers{{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(zipped);
  EXPECT_EQ(zipped->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(zipped->get_header_value("Vary"), "Accept-Encoding");
  EXPECT_LT(zipped->body.size(), identity->body.size() / 2);
  const auto unzipped = plain.Get("/api/scenes", httplib::Headers{{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(unzipped);
  EXPECT_EQ(unzipped->body, identity->body);  // the client's gunzip gives the same bytes
  const auto brotli_only = raw.Get("/api/scenes", httplib::Headers{{"Accept-Encoding", "br"}});
  ASSERT_TRUE(brotli_only);
  EXPECT_FALSE(brotli_only->has_header("Content-Encoding"));
  EXPECT_EQ(brotli_only->body, identity->body);
  // The script: gzipped (once per version of the file), the same bytes once unzipped.
  const auto js = raw.Get("/app.js", httplib::Headers{{"Accept-Encoding", "gzip, br"}});
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(js->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
  EXPECT_LT(js->body.size(), script.size() / 3);
  const auto js_plain = plain.Get("/app.js", httplib::Headers{{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(js_plain);
  EXPECT_EQ(js_plain->body, script);
  std::ofstream(web / "app.js") << "export const changed = 1;\n" << script;  // a new version is compressed anew
  const auto changed = plain.Get("/app.js", httplib::Headers{{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(changed);
  EXPECT_EQ(changed->body, "export const changed = 1;\n" + script);
  const auto js_identity = raw.Get("/app.js");
  ASSERT_TRUE(js_identity);
  EXPECT_FALSE(js_identity->has_header("Content-Encoding"));
  // Text: gzip whatever the order and weights of the client's encodings, never br.
  std::string style;
  for (int i = 0; i < 200; ++i) style += ".rule" + std::to_string(i) + " { margin: " + std::to_string(i) + "px; }\n";
  std::ofstream(web / "style.css") << style;
  for (const std::string accept : {"gzip, deflate, br", "br;q=1.0, gzip;q=0.5", "br, gzip", "gzip,\tbr", "BR, gzip",
                                    "x-br, gzip", "brotli, gzip"}) {
    const auto css = raw.Get("/style.css", httplib::Headers{{"Accept-Encoding", accept}});
    ASSERT_TRUE(css) << accept;
    EXPECT_EQ(css->get_header_value("Content-Encoding"), "gzip") << accept;
  }
  const auto css_plain = plain.Get("/style.css", httplib::Headers{{"Accept-Encoding", "br, gzip"}});
  ASSERT_TRUE(css_plain);
  EXPECT_EQ(css_plain->body, style);
  for (const std::string accept : {"br", "x-br", "br;q=1.0"}) {
    const auto css_br_only = raw.Get("/style.css", httplib::Headers{{"Accept-Encoding", accept}});
    ASSERT_TRUE(css_br_only) << accept;
    EXPECT_FALSE(css_br_only->has_header("Content-Encoding")) << accept;
    EXPECT_EQ(css_br_only->body, style) << accept;
  }
}

TEST(ServerHardening, TheStoreIsHeldByOneServerAtATime) {
  testing::TempDir dir;
  const auto path = dir.path() / "one.db";
  {
    SqliteStore first(path);
    try {
      SqliteStore second(path);
      ADD_FAILURE() << "a second store opened a held database";
    } catch (const StoreInUse& e) {
      EXPECT_NE(std::string(e.what()).find("the database is in use by another coactive server (process " +
                                            std::to_string(::getpid()) + ")"),
                std::string::npos)
          << e.what();
    }
  }
  SqliteStore again(path);  // released with the first
  EXPECT_EQ(again.count("sessions"), 0);
}

TEST(ServerHardening, HostOriginAndContentTypeAreCheckedBeforeAnyRoute) {
  testing::TempDir dir;
  Running server(dir.path() / "guard.db");
  const json created = server.post("/api/sessions", {{"user", "a"}, {"scene", "default"}, {"candidates", 4}}).second;
  const std::string id = created["id"];
  const json task = server.call("GET", "/api/sessions/" + id + "/tasks/0").second;
  const auto before = counts(server.store());
  const std::string body = json{{"chosen", task["ranking"][1]["id"]}}.dump();
  std::string path = "/api/sessions/" + id + "/tasks/0/rerank";
  auto request = [&](const std::string& method, const std::string& host, const std::string& extra, const std::string& payload) {
    RawConnection c(server.port());
    EXPECT_TRUE(c.connected());
    c.send(method + " " + path + " HTTP/1.1\r\nHost: " + host + "\r\n" + extra + "Content-Length: " +
           std::to_string(payload.size()) + "\r\nConnection: close\r\n\r\n" + payload);
    return c.receive_all();
  };
  const std::string own = "127.0.0.1:" + std::to_string(server.port());
  // DNS rebinding: a page of evil.example whose name now resolves to 127.0.0.1.
  std::string r = request("POST", "evil.example:" + std::to_string(server.port()), "Content-Type: application/json\r\n", body);
  EXPECT_EQ(status_of(r), 403) << r;
  EXPECT_NE(r.find("does not answer for the host 'evil.example'"), std::string::npos) << r;
  path = "/api";
  EXPECT_EQ(status_of(request("GET", "evil.example", "", "")), 403);
  path = "/api/sessions/" + id + "/tasks/0/rerank";
  // Cross-site request forgery: a form or fetch from another site, even with the right Host.
  r = request("POST", own, "Origin: http://evil.example\r\nContent-Type: application/json\r\n", body);
  EXPECT_EQ(status_of(r), 403) << r;
  EXPECT_NE(r.find("a write from another site ('http://evil.example') is refused"), std::string::npos) << r;
  // A "simple" cross-site POST (text/plain needs no preflight) without an Origin header.
  r = request("POST", own, "Content-Type: text/plain\r\n", body);
  EXPECT_EQ(status_of(r), 415) << r;
  EXPECT_EQ(counts(server.store()), before);
  // The server's own page (same origin) and loopback names are answered.
  r = request("POST", "localhost:" + std::to_string(server.port()),
              "Origin: http://localhost:" + std::to_string(server.port()) + "\r\nContent-Type: application/json; charset=utf-8\r\n", body);
  EXPECT_EQ(status_of(r), 200) << r;
  path = "/api";
  EXPECT_EQ(status_of(request("GET", "[::1]:" + std::to_string(server.port()), "", "")), 200);
}

TEST(ServerHardening, AllowedHostsOfAServerOnEveryAddress) {
  testing::TempDir dir;
  Running server(dir.path() / "hosts.db", "a-token-of-ours", [](HttpServerOptions& http) {
    http.host = "0.0.0.0";
    http.allowed_hosts = {"robot-lab.example"};
  });
  auto get = [&](const std::string& host) {
    RawConnection c(server.port());
    c.send("GET /api HTTP/1.1\r\nHost: " + host + "\r\nAuthorization: Bearer a-token-of-ours\r\nConnection: close\r\n\r\n");
    return status_of(c.receive_all());
  };
  EXPECT_EQ(get("robot-lab.example:8080"), 200);
  EXPECT_EQ(get("ROBOT-LAB.example"), 200);
  EXPECT_EQ(get("localhost"), 200);
  EXPECT_EQ(get("elsewhere.example"), 403);
}

TEST(ServerHardening, ConnectionsPerClientAreCappedAndSlowClientsAreCut) {
  testing::TempDir dir;
  Running server(dir.path() / "slow.db", "", [](HttpServerOptions& http) {
    http.max_connections_per_client = 2;
    http.request_deadline = 1.0;
  });
  // Two slow clients, each dripping a header line: they hold their workers...
  RawConnection slow1(server.port()), slow2(server.port());
  ASSERT_TRUE(slow1.send("GET /api HTTP/1.1\r\n"));
  ASSERT_TRUE(slow2.send("GET /api HTTP/1.1\r\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // ...a third connection from the same address is refused at once...
  RawConnection third(server.port());
  const std::string refused = third.receive_all();
  EXPECT_EQ(status_of(refused), 429) << refused;
  EXPECT_NE(refused.find("this client has 2 connections open"), std::string::npos) << refused;
  // ...and neither is served past the deadline: the server closes them, whatever they send.
  bool cut = false;
  std::string late;
  for (int i = 0; i < 100 && !cut; ++i) {
    slow1.send("X-Drip: " + std::to_string(i) + "\r\n");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (slow1.readable()) {  // the server's last word, then the end of the connection
      late = slow1.receive_all();
      cut = true;
    }
  }
  EXPECT_TRUE(cut) << "a client dripping headers kept its connection for 10 s";
  EXPECT_TRUE(late.empty() || status_of(late) == 408) << late;
  EXPECT_NE(late.find("the request was not delivered within 1 s"), std::string::npos) << late;
  const std::string answer = slow2.receive_all();  // closed without an answer, or a 4xx
  EXPECT_TRUE(answer.empty() || status_of(answer) >= 400) << answer;
  // With them gone, the same client is served again.
  const auto r = server.call("GET", "/api");
  EXPECT_EQ(r.first, 200);
}

TEST(ServerHardening, AParticipantsKeyReachesItsOwnSessionOnly) {
  testing::TempDir dir;
  const std::string operator_token = "operator-token-1";
  Running server(dir.path() / "study.db", operator_token);
  httplib::Client& client = server.client();
  const httplib::Headers as_operator = {{"Authorization", "Bearer " + operator_token}};
  auto create = [&](const std::string& user) {
    auto r = client.Post("/api/sessions", as_operator, json{{"user", user}, {"scene", "default"}, {"candidates", 4}}.dump(),
                         "application/json");
    EXPECT_TRUE(r);
    EXPECT_EQ(r->status, 201) << r->body;
    return json::parse(r->body);
  };
  const json a = create("p1"), b = create("p2");
  const std::string key = a["participant_key"];
  EXPECT_TRUE(std::regex_match(key, std::regex("[0-9a-f]{32}"))) << key;
  EXPECT_EQ(a["participant_link"], "/?session=" + a["id"].get<std::string>() + "&token=" + key);
  EXPECT_NE(key, b["participant_key"]);
  const httplib::Headers as_participant = {{"Authorization", "Bearer " + key}};
  auto status = [&](const std::string& method, const std::string& path, const httplib::Headers& headers,
                    const std::string& body = "") {
    auto r = method == "GET" ? client.Get(path.c_str(), headers) : client.Post(path.c_str(), headers, body, "application/json");
    return r ? r->status : -1;
  };
  const std::string own = "/api/sessions/" + a["id"].get<std::string>();
  const std::string other = "/api/sessions/" + b["id"].get<std::string>();
  EXPECT_EQ(status("GET", own, as_participant), 200);
  EXPECT_EQ(status("GET", own + "/tasks/0", as_participant), 200);
  EXPECT_EQ(status("GET", own + "/robot.urdf?token=" + key, {}), 200);  // the page loads it by address
  const json task = json::parse(client.Get((own + "/tasks/0").c_str(), as_participant)->body);
  EXPECT_EQ(status("POST", own + "/tasks/0/rerank", as_participant, json{{"chosen", task["ranking"][1]["id"]}}.dump()), 200);
  EXPECT_EQ(status("GET", "/api", as_participant), 200);
  // Another participant's session, the list of sessions, the study records, a new session:
  // refused with 403 (the key is known, it does not reach there).
  EXPECT_EQ(status("GET", other, as_participant), 403);
  EXPECT_EQ(status("POST", other + "/undo", as_participant), 403);
  EXPECT_EQ(status("GET", "/api/sessions", as_participant), 403);
  EXPECT_EQ(status("GET", "/api/study", as_participant), 403);
  EXPECT_EQ(status("POST", "/api/sessions", as_participant, json{{"scene", "default"}}.dump()), 403);
  // No token, or a made-up one: 401. The operator reaches everything.
  EXPECT_EQ(status("GET", own, {}), 401);
  EXPECT_EQ(status("GET", own, {{"Authorization", "Bearer 0123456789abcdef0123456789abcdef"}}), 401);
  EXPECT_EQ(status("GET", other, as_operator), 200);
  EXPECT_EQ(status("GET", "/api/sessions", as_operator), 200);
  // Keys survive a restart with their sessions (checked through the service).
  EXPECT_EQ(server.service().session_of_participant_key(key), a["id"].get<std::string>());
  // The store keeps the key's SHA-256 (here computed with OpenSSL directly), not the key: an
  // archive or a copy of the database does not open the session.
  const SessionRecord stored = *server.store().session(a["id"].get<std::string>());
  EXPECT_FALSE(stored.spec.contains("participant_key"));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  ASSERT_EQ(EVP_Digest(key.data(), key.size(), digest, &length, EVP_sha256(), nullptr), 1);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    char pair[3];
    std::snprintf(pair, sizeof(pair), "%02x", digest[i]);
    hex += pair;
  }
  EXPECT_EQ(stored.spec["participant_key_sha256"], hex);
  EXPECT_EQ(stored.spec.dump().find(key), std::string::npos);
  const auto archive = client.Get(("/api/sessions/" + a["id"].get<std::string>() + "/archive").c_str(), as_operator);
  ASSERT_TRUE(archive);
  EXPECT_EQ(archive->body.find(key), std::string::npos);
}

TEST(ServerHardening, APostedSceneNamesFilesInTheSceneDirectoriesOnly) {
  testing::TempDir dir;
  dir.write("allowed/robot/baxter.urdf", std::string(*embedded_resource("robots/baxter.urdf")));
  dir.write("outside/baxter.urdf", std::string(*embedded_resource("robots/baxter.urdf")));
  std::filesystem::create_directories(dir.path() / "allowed" / "links");
  std::filesystem::create_symlink(dir.path() / "outside", dir.path() / "allowed" / "links" / "out");
  auto scene_with = [&](const std::string& model) {
    json scene = scene_to_json(builtin_scene("baxter-checkout"));
    scene["robot"]["model"] = model;
    return scene;
  };
  Running closed(dir.path() / "closed.db");
  const auto before = counts(closed.store());
  // Whether the file exists or not, the answer is the same: it tells nothing of the disk.
  for (const std::string& model : {std::string("/etc/passwd"), std::string("/no/such/file.urdf"),
                                   (dir.path() / "allowed/robot/baxter.urdf").string()}) {
    const auto r = closed.post("/api/sessions", {{"scene", scene_with(model)}, {"candidates", 4}});
    expect_error(r, 403, "scene.robot.model");
    EXPECT_EQ(r.second["error"]["message"],
              "this server takes no files from a posted scene (its operator names the directories it may read with "
              "--scene-dir)");
  }
  EXPECT_EQ(counts(closed.store()), before);
  Running confined(dir.path() / "confined.db", "", {},
                   [&](ServiceOptions& o) { o.scene_directories = {dir.path() / "allowed"}; });
  EXPECT_EQ(confined.post("/api/sessions", {{"scene", scene_with((dir.path() / "allowed/robot/baxter.urdf").string())},
                                           {"candidates", 4}})
                .first,
            201);
  for (const std::string& model : {(dir.path() / "outside/baxter.urdf").string(),
                                   (dir.path() / "allowed/../outside/baxter.urdf").string(),
                                   (dir.path() / "allowed/links/out/baxter.urdf").string()}) {
    const auto r = confined.post("/api/sessions", {{"scene", scene_with(model)}, {"candidates", 4}});
    expect_error(r, 403, "scene.robot.model");
    EXPECT_EQ(r.second["error"]["message"], "a posted scene may name files under the server's scene directories only") << model;
  }
  json mesh = testing::minimal_scene();
  mesh["objects"].push_back({{"name", "secret"}, {"shape", {{"type", "mesh"}, {"file", "file:///etc/hostname"}}},
                             {"pose", {{"position", {1.1, 0.5, 0.8}}}}});
  expect_error(confined.post("/api/sessions", {{"tasks", {{{"scene", mesh}}}}, {"candidates", 4}}), 403,
               "tasks[0].scene.objects[2].shape.file");
}

TEST(ServerHardening, EveryResourceIsBounded) {
  testing::TempDir dir;
  Running server(dir.path() / "bounds.db", "", [](HttpServerOptions& http) {
    http.requests_per_second = 0.5;
    http.request_burst = 40;
  }, [](ServiceOptions& o) {
    o.max_sessions = 2;
    o.max_session_candidates = 10;
    o.max_corrections_per_task = 1;
    o.max_events_per_session = 3;
  });
  // Candidates per session: 2 tasks of 6 are 12, over 10.
  const auto big = server.post("/api/sessions", {{"tasks", {"default", "default"}}, {"candidates", 6}});
  expect_error(big, 413, "candidates");
  const std::string id = server.post("/api/sessions", {{"candidates", 4}}).second["id"];
  ASSERT_EQ(server.post("/api/sessions", {{"candidates", 4}}).first, 201);
  expect_error(server.post("/api/sessions", {{"candidates", 4}}), 429);  // sessions
  // Corrections per task: the second waypoint correction is refused, the re-rank is not.
  auto correct = [&]() {
    const std::string base = ranking(server, id).front()["id"];
    const json trajectory = server.call("GET", "/api/sessions/" + id + "/tasks/0/trajectories/" + base).second;
    std::vector<double> q = trajectory["waypoints"][25]["q"];
    q[0] += 0.01;
    return server.post("/api/sessions/" + id + "/tasks/0/waypoint", {{"trajectory", base}, {"index", 25}, {"q", q}});
  };
  ASSERT_EQ(correct().first, 200);
  const auto second = correct();
  expect_error(second, 429);
  EXPECT_NE(second.second["error"]["message"].get<std::string>().find("1 corrected trajectories, its limit"), std::string::npos);
  // Events per session: 3, then 429 whatever the feedback.
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", ranking(server, id).back()["id"]}}).first, 200);
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", ranking(server, id).back()["id"]}}).first, 200);
  const auto over = server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", ranking(server, id).back()["id"]}});
  expect_error(over, 429);
  EXPECT_EQ(server.store().events(id).size(), 3u);
  // Requests per client: the bucket of 40 is spent by now; the next ones wait for tokens.
  int limited = 0;
  std::string retry;
  for (int i = 0; i < 50 && limited == 0; ++i) {
    auto r = server.client().Get("/api");
    if (r && r->status == 429) {
      ++limited;
      retry = r->get_header_value("Retry-After");
    }
  }
  EXPECT_EQ(limited, 1);
  EXPECT_EQ(retry, "1");
}

TEST(ServerHardening, ASessionIsArchivedThenDeleted) {
  testing::TempDir dir;
  const std::string token = "operator-token-2";
  Running server(dir.path() / "delete.db", token);
  httplib::Client& client = server.client();
  const httplib::Headers as_operator = {{"Authorization", "Bearer " + token}};
  auto r = client.Post("/api/sessions", as_operator, json{{"candidates", 4}}.dump(), "application/json");
  ASSERT_TRUE(r);
  const json created = json::parse(r->body);
  const std::string id = created["id"], key = created["participant_key"];
  const httplib::Headers as_participant = {{"Authorization", "Bearer " + key}};
  const json task = json::parse(client.Get(("/api/sessions/" + id + "/tasks/0").c_str(), as_operator)->body);
  ASSERT_EQ(client.Post(("/api/sessions/" + id + "/tasks/0/rerank").c_str(), as_participant,
                        json{{"chosen", task["ranking"][2]["id"]}}.dump(), "application/json")->status,
            200);
  // The participant may neither take the archive nor delete.
  EXPECT_EQ(client.Get(("/api/sessions/" + id + "/archive").c_str(), as_participant)->status, 403);
  EXPECT_EQ(client.Delete(("/api/sessions/" + id).c_str(), as_participant)->status, 403);
  // The archive holds everything stored of it.
  r = client.Get(("/api/sessions/" + id + "/archive").c_str(), as_operator);
  ASSERT_EQ(r->status, 200);
  const json archive = json::parse(r->body);
  EXPECT_EQ(archive["format"], "coactive-session-archive");
  EXPECT_EQ(archive["session"]["id"], id);
  EXPECT_EQ(archive["events"].size(), 1u);
  EXPECT_EQ(archive["models"].size(), 1u);  // the initial model: checkpoints come every 100 events
  EXPECT_EQ(archive["candidates"].size(), 1u);
  EXPECT_EQ(archive["candidates"][0]["trajectories"]["trajectories"].size(), 4u);
  // Deleted: gone from the server and from every table, the key with it.
  r = client.Delete(("/api/sessions/" + id).c_str(), as_operator);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(client.Get(("/api/sessions/" + id).c_str(), as_operator)->status, 404);
  EXPECT_EQ(client.Delete(("/api/sessions/" + id).c_str(), as_operator)->status, 404);
  EXPECT_EQ(client.Get(("/api/sessions/" + id).c_str(), as_participant)->status, 401);
  EXPECT_EQ(counts(server.store()), (std::vector<std::int64_t>{0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(server.service().session_count(), 0u);
}

TEST(ServerHardening, FeedbackOnARankingThatMovedOnIsAConflict) {
  // Two tabs on one session: the second answers a ranking the first has already changed.
  testing::TempDir dir;
  Running server(dir.path() / "stale.db");
  const std::string id = create_default(server);
  const std::string path = "/api/sessions/" + id + "/tasks/0/rerank";
  const json seen = ranking(server, id);
  auto first = server.post(path, {{"chosen", seen.back()["id"]}, {"model_version", 0}});
  ASSERT_EQ(first.first, 200) << first.second.dump();
  EXPECT_EQ(first.second["model_version"], 1);
  const auto before = counts(server.store());
  auto second = server.post(path, {{"chosen", seen[1]["id"]}, {"model_version", 0}});
  expect_error(second, 409, "model_version");
  EXPECT_EQ(second.second["model_version"], 1);
  EXPECT_EQ(second.second["ranking"], ranking(server, id));  // what the stale tab should show now
  EXPECT_EQ(counts(server.store()), before);
  // The same for a waypoint correction and a satisfaction; with the version now, accepted.
  expect_error(server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 4}, {"model_version", 0}}), 409,
               "model_version");
  EXPECT_EQ(server.post("/api/sessions/" + id + "/tasks/0/satisfied", {{"score", 4}, {"model_version", 1}}).first, 200);
  // Without a version, feedback is applied to the model as it is (programs that do not care).
  EXPECT_EQ(counts(server.store())[2], before[2] + 1);
}

/// Runs the command line; returns its exit code and stderr.
std::pair<int, std::string> run_cli(const std::string& arguments, const std::string& environment = "") {
  testing::TempDir dir;
  const auto err = dir.path() / "err";
  const std::string command = environment + " " + COACTIVE_CLI_PATH + " " + arguments + " >/dev/null 2>" + err.string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::read_text(err)};
}

TEST(ServerHardening, ServeFailsClosed) {
  testing::TempDir dir;
  const std::string db = (dir.path() / "s.db").string();
  // An empty token, given either way, is refused rather than read as "no token".
  auto [code, err] = run_cli("serve --no-default-session --port 0 --db " + db + " --token ''");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--token: an empty access token would leave the server open"), std::string::npos) << err;
  std::tie(code, err) = run_cli("serve --no-default-session --port 0 --db " + db, "COACTIVE_TOKEN=");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--token: an empty access token"), std::string::npos) << err;
  // Every address, no token: refused unless --insecure says so.
  std::tie(code, err) = run_cli("serve --no-default-session --port 0 --host 0.0.0.0 --db " + db);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--host: '0.0.0.0' is reachable from other machines: give an access token"), std::string::npos) << err;
  // A trusted proxy that is no address; a proxy without a token (it reaches other machines, and
  // a page on the proxy's machine could send the forwarded headers).
  std::tie(code, err) = run_cli("serve --no-default-session --port 0 --db " + db + " --trusted-proxy proxy.lab.example");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--trusted-proxy: 'proxy.lab.example' is not an IP address or a range"), std::string::npos) << err;
  std::tie(code, err) = run_cli("serve --no-default-session --port 0 --db " + db + " --trusted-proxy 127.0.0.1");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--trusted-proxy: behind a proxy the server is reachable from other machines: give an access token"),
            std::string::npos)
      << err;
  // A port another server holds, and a database another server holds.
  Running holder(dir.path() / "held.db");
  std::tie(code, err) = run_cli("serve --no-default-session --port " + std::to_string(holder.port()) + " --db " + db);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--port: cannot listen on 127.0.0.1:" + std::to_string(holder.port()) +
                     " (another server holds that port"),
            std::string::npos)
      << err;
  std::tie(code, err) = run_cli("serve --no-default-session --port 0 --db " + (dir.path() / "held.db").string());
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--db: " + (dir.path() / "held.db").string() + ": the database is in use by another coactive server"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace coactive
