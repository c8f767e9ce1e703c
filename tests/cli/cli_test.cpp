// The command-line tool, run as a user runs it: exit codes, messages and JSON output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/robot/robot_model.h"
#include "synthetic_suite.h"
#include "test_support.h"

namespace coactive {
namespace {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

CliRun run(const std::string& arguments) {
  testing::TempDir dir;
  const auto err_file = dir.path() / "stderr";
  const std::string command = std::string(COACTIVE_CLI_PATH) + " " + arguments + " 2>" + err_file.string();
  CliRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.err = testing::read_text(err_file);
  return result;
}

TEST(Cli, HelpEverywhere) {
  for (const std::string command :
       {"", "run", "sample", "bench sample", "features", "features table", "eval", "train", "rank", "explain", "experiment",
        "report", "dataset build", "scene check", "suite list", "suite scenes", "robot info", "fk", "serve",
        "bench serve", "bench load"}) {
    const CliRun r = run(command + " --help");
    EXPECT_EQ(r.code, 0) << command;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << command << ": " << r.out;
  }
}

TEST(Cli, BenchLoadSendsACrowdToARealServerAndChecksTheStore) {
  // A small crowd against a real `serve` process: every request answered (200, or 422 when two
  // clients chose the same candidate and it became the top), and every acknowledged event stored.
  const CliRun r = run("bench load --json --sessions 3 --clients 3 --requests 30 --candidates 5");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["sessions"], 3);
  EXPECT_EQ(doc["alone"]["requests"], 30);
  EXPECT_EQ(doc["alone"]["statuses"]["200"], 30);
  EXPECT_EQ(doc["crowd"]["requests"], 30);
  std::size_t answered = 0;
  for (const auto& [status, count] : doc["crowd"]["statuses"].items()) {
    EXPECT_TRUE(status == "200" || status == "422") << status;
    answered += count.get<std::size_t>();
  }
  EXPECT_EQ(answered, 30u);
  EXPECT_EQ(doc["crowd"]["errors"], 0);
  EXPECT_EQ(doc["store_check"]["lost"], 0);
  EXPECT_EQ(doc["store_check"]["stored"], doc["store_check"]["acknowledged"]);
  EXPECT_EQ(doc["store_check"]["acknowledged"].get<std::size_t>(),
            30u + doc["crowd"]["statuses"]["200"].get<std::size_t>());
  EXPECT_GT(doc["crowd"]["p99_ms"].get<double>(), 0.0);
  // Bad input names the option (exit 2) before any server starts.
  const CliRun two = run("bench load --processes 2 --sessions 1 --requests 1");
  EXPECT_EQ(two.code, 2);
  EXPECT_NE(two.err.find("--processes"), std::string::npos) << two.err;
  const CliRun kill = run("bench load --kill-after 5 --sessions 1 --requests 10");
  EXPECT_EQ(kill.code, 2);
  EXPECT_NE(kill.err.find("--kill-after"), std::string::npos) << kill.err;
  const CliRun file = run("bench load --db some.db --sessions 1 --requests 1");
  EXPECT_EQ(file.code, 2);
  EXPECT_NE(file.err.find("--db"), std::string::npos) << file.err;
}

TEST(Cli, SuiteListJson) {
  const CliRun r = run("suite list --suite grocery --seed 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["suites"].size(), 1u);
  const auto& suite = doc["suites"][0];
  EXPECT_EQ(suite["name"], "grocery");
  EXPECT_EQ(suite["robot"], "baxter");
  EXPECT_EQ(suite["seed"], 3);
  ASSERT_EQ(suite["tasks"].size(), 16u);
  EXPECT_EQ(suite["tasks"][0]["id"], "flower-vase");
  EXPECT_EQ(suite["tasks"][0]["category"], "manipulation");
  const auto& scenarios = suite["tasks"][0]["scenarios"];
  ASSERT_EQ(scenarios.size(), 5u);
  EXPECT_EQ(scenarios[2]["split"], "new-object");
  EXPECT_EQ(scenarios[2]["environment"], "checkout-lane");
  EXPECT_EQ(scenarios[2]["object"], "potted_plant");
  const CliRun both = run("suite list --json");
  ASSERT_EQ(both.code, 0) << both.err;
  const auto all = nlohmann::json::parse(both.out);
  ASSERT_EQ(all["suites"].size(), 2u);
  EXPECT_EQ(all["suites"][0]["tasks"].size(), 35u);
  EXPECT_EQ(all["suites"][0]["scenarios"], 175);
}

TEST(Cli, SuiteScenesWritesReadableScenes) {
  testing::TempDir dir;
  const CliRun r = run("suite scenes --suite household --seed 2 --out " + (dir.path() / "h").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto suite = nlohmann::json::parse(testing::read_text(dir.path() / "h" / "suite.json"));
  EXPECT_EQ(suite["seed"], 2);
  ASSERT_EQ(suite["tasks"].size(), 35u);
  const std::string scene = suite["tasks"][8]["scenarios"][3]["scene"];
  EXPECT_EQ(scene, "pour-bottle-into-cup/new-environment/scene.json");
  const CliRun check = run("scene check " + (dir.path() / "h" / scene).string());
  EXPECT_EQ(check.code, 0) << check.err;
}

TEST(Cli, UnknownSuiteIsBadInput) {
  for (const std::string command : {"suite list --suite warehouse", "suite scenes --suite warehouse --out /tmp/x"}) {
    const CliRun r = run(command);
    EXPECT_EQ(r.code, 2) << command;
    EXPECT_NE(r.err.find("--suite"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("warehouse"), std::string::npos) << r.err;
  }
}

TEST(Cli, ServeRefusesABadAccessTokenBeforeOpeningAnything) {
  testing::TempDir dir;
  const auto db = dir.path() / "never.db";
  const std::string serve = "serve --port 0 --no-default-session --db " + db.string();
  for (const std::string token : {"short", "'has spaces in it'", "'semi;colon-token'"}) {
    const CliRun r = run(serve + " --token " + token);
    EXPECT_EQ(r.code, 2) << token << ": " << r.err;
    EXPECT_NE(r.err.find("--token"), std::string::npos) << r.err;
  }
  // The same check for a token from the environment.
  ASSERT_EQ(setenv("COACTIVE_TOKEN", "tiny", 1), 0);
  const CliRun r = run(serve);
  unsetenv("COACTIVE_TOKEN");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--token"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(db)) << "a refused token must not create the database";
}

TEST(Cli, FkJsonMatchesTheLibrary) {
  const CliRun r = run("fk --robot baxter --arm left --q 0.1,-0.2,0.3,0.4,-0.5,0.6,0.7 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const RobotModel robot = RobotModel::load("baxter", "left");
  Eigen::VectorXd q(7);
  q << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7;
  const auto frames = robot.forward_kinematics(q);
  ASSERT_EQ(doc["frames"].size(), frames.size());
  // The joints as read (wrapped as the robot wraps them), in chain order.
  ASSERT_EQ(doc["joints"].size(), 7u);
  EXPECT_EQ(doc["joints"][0]["name"], "left_s0");
  EXPECT_EQ(doc["joints"][6]["value"].get<double>(), 0.7);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& pose = doc["frames"][i];
    EXPECT_EQ(pose["link"], robot.frames()[i].link);
    const int joint = robot.frames()[i].joint;
    EXPECT_EQ(pose["joint"], joint < 0 ? nlohmann::json() : nlohmann::json(robot.joints()[static_cast<std::size_t>(joint)].name));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(pose["position"][k].get<double>(), frames[i].translation()[k], 1e-12);
    const Eigen::Quaterniond expected(frames[i].rotation());
    const Eigen::Quaterniond got(pose["orientation"][3].get<double>(), pose["orientation"][0].get<double>(),
                                 pose["orientation"][1].get<double>(), pose["orientation"][2].get<double>());
    EXPECT_NEAR(expected.angularDistance(got), 0.0, 1e-9);
  }
}

TEST(Cli, FkWithCustomChain) {
  const CliRun r = run("fk --robot pr2 --chain r_shoulder_pan_link:r_elbow_flex_link --q 0,0,0 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_FALSE(doc["frames"].empty());
  EXPECT_EQ(doc["frames"].front()["link"], "r_shoulder_pan_link");
  EXPECT_EQ(doc["frames"].back()["link"], "r_elbow_flex_link");
  std::vector<std::string> links;
  for (const auto& frame : doc["frames"]) links.push_back(frame["link"]);
  EXPECT_NE(std::find(links.begin(), links.end(), "r_upper_arm_link"), links.end());
  EXPECT_EQ(std::find(links.begin(), links.end(), "r_forearm_link"), links.end());
}

TEST(Cli, FkBadInput) {
  CliRun r = run("fk --robot pr2 --q 0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--q: expected 7 joint values"), std::string::npos) << r.err;
  r = run("fk --robot pr2 --q 0,0,zero,0,0,0,0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--q[2]: not a number: 'zero'"), std::string::npos) << r.err;
  r = run("fk --robot pr2 --chain torso_lift_link --q 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--chain: expected BASE:TIP"), std::string::npos) << r.err;
  r = run("fk --robot pr2 --chain torso_lift_link:r_hand --q 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--chain: no link named 'r_hand'"), std::string::npos) << r.err;
  r = run("fk --robot pr2 --q 0,0,0,0,0,0,0,");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--q: trailing comma"), std::string::npos) << r.err;
  r = run("fk --robot nothing.urdf --q 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--robot"), std::string::npos) << r.err;
}

TEST(Cli, RobotInfoJson) {
  const CliRun r = run("robot info --robot baxter --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["joints"].size(), 7u);
  EXPECT_EQ(doc["tool_frame"], "right_gripper");
  EXPECT_EQ(doc["joints"][3]["name"], "right_e1");
  EXPECT_DOUBLE_EQ(doc["joints"][3]["lower"].get<double>(), -0.05);
}

TEST(Cli, RobotInfoNamesAnArmOnlyForTwoArmedPresets) {
  testing::TempDir dir;
  const auto urdf = dir.write("arm.urdf", R"(<robot name="one_arm">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.3 0 0"/></joint>
</robot>)");
  const CliRun one = run("robot info --robot " + urdf.string() + " --chain base:tool");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(one.out.rfind("robot      one_arm (" + urdf.string() + "), chain as given\n", 0), 0u) << one.out;
  const CliRun pr2 = run("robot info --robot pr2 --arm left");
  ASSERT_EQ(pr2.code, 0) << pr2.err;
  EXPECT_EQ(pr2.out.rfind("robot      pr2 (<built-in pr2>), left arm\n", 0), 0u) << pr2.out;
}

TEST(Cli, APandaFromItsUrdfAndSrdfFilesDrivesTheMainJobAndSampling) {
  // A robot description as MoveIt users have it: a URDF and its SRDF, side by side, with no
  // chain, collision pairs or start configuration written in the scene.
  testing::TempDir dir;
  const std::filesystem::path source(COACTIVE_SOURCE_DIR);
  dir.write("description/panda.urdf", testing::read_text(source / "robots/panda.urdf"));
  dir.write("description/panda.srdf", testing::read_text(source / "robots/panda.srdf"));
  nlohmann::json scene = nlohmann::json::parse(testing::read_text(source / "scenes/panda-kitchen.json"));
  scene["robot"] = {{"model", "description/panda.urdf"}, {"srdf", "description/panda.srdf"}, {"start", "ready"}};
  const auto file = dir.write("scene.json", scene.dump());
  const CliRun r = run("run --scene " + file.string() + " --count 4 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["robot"]["group"], "panda_arm");
  EXPECT_EQ(doc["robot"]["chain"]["tip"], "panda_link8");
  EXPECT_EQ(doc["robot"]["allowed_collisions"].size(), 16u);
  EXPECT_EQ(doc["start"]["q"], nlohmann::json::parse("[0, -0.785, 0, -2.356, 0, 1.571, 0.785]"));
  EXPECT_TRUE(doc["goal"]["reachable"].get<bool>());
  EXPECT_EQ(doc["candidates"].size(), 4u);
  const CliRun sampled = run("sample --scene " + file.string() + " --count 3 --quiet");
  ASSERT_EQ(sampled.code, 0) << sampled.err;
  EXPECT_EQ(nlohmann::json::parse(sampled.out)["trajectories"].size(), 3u);
  // The kitchen's objects from a MoveIt .scene file, their attributes and the counter's role
  // given beside it: the same task, the same distances.
  dir.write("kitchen.scene", R"(kitchen
* counter
0.35 0 -0.455
0 0 0 1
1
box
0.8 1.6 0.9
0 0 0
0 0 0 1
0 0 0 0
0
* laptop
0.55 -0.12 0.006
0 0 0 1
1
box
0.24 0.32 0.02
0 0 0
0 0 0 1
0 0 0 0
0
* knife
0.45 0.3 0.006
0 0 0 1
1
box
0.03 0.22 0.02
0 0 0
0 0 0 1
0 0 0 0
0
* bowl_of_soup
0.3 -0.25 0.031
0 0 0 1
1
cylinder
0.08 0.07
0 0 0
0 0 0 1
0 0 0 0
0
* person
1.05 -0.1 -0.05
0 0 0 1
1
cylinder
0.2 1.7
0 0 0
0 0 0 1
0 0 0 0
0
.
)");
  nlohmann::json from_moveit = scene;
  from_moveit["objects"] = nlohmann::json::array();
  from_moveit["moveit_scene"] = {{"file", "kitchen.scene"},
                                 {"attributes", {{"laptop", {"electronic"}}, {"knife", {"sharp"}},
                                                 {"bowl_of_soup", {"liquid", "hot"}}, {"person", {"human"}}}},
                                 {"surfaces", {"counter"}}};
  const CliRun moveit = run("run --scene " + dir.write("moveit.json", from_moveit.dump()).string() + " --count 4 --json");
  ASSERT_EQ(moveit.code, 0) << moveit.err;
  EXPECT_EQ(nlohmann::json::parse(moveit.out)["goal"]["object_distances"], doc["goal"]["object_distances"]);
  // The same robot by --robot and --srdf.
  const CliRun info = run("robot info --robot " + (dir.path() / "description/panda.urdf").string() + " --srdf " +
                          (dir.path() / "description/panda.srdf").string() + " --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["named_states"]["extended"].size(), 7u);
  // A state the SRDF lacks, a group it lacks, a group without an SRDF: bad input, named.
  scene["robot"]["start"] = "home";
  const CliRun home = run("run --scene " + dir.write("home.json", scene.dump()).string());
  EXPECT_EQ(home.code, 2);
  EXPECT_NE(home.err.find("robot.start: no group state 'home' of " + (dir.path() / "description/panda.srdf").string() +
                          " covers the chain's joints (states that do: ready, extended)"),
            std::string::npos)
      << home.err;
  const CliRun group = run("robot info --robot panda --group arm");
  EXPECT_EQ(group.code, 2);
  EXPECT_NE(group.err.find("--group: the SRDF <built-in panda srdf> has no group 'arm' (it has: panda_arm, hand, panda_arm_hand)"),
            std::string::npos)
      << group.err;
  scene["robot"] = {{"model", "description/panda.urdf"}, {"group", "panda_arm"}};
  const CliRun no_srdf = run("run --scene " + dir.write("no-srdf.json", scene.dump()).string());
  EXPECT_EQ(no_srdf.code, 2);
  EXPECT_NE(no_srdf.err.find("robot.group: a planning group needs the robot's SRDF: name it in robot.srdf"), std::string::npos)
      << no_srdf.err;
}

TEST(Cli, JsonErrorsAreOneJsonLineOnStderr) {
  // Bad input (exit 2), a task that cannot be done (exit 3) and a command line CLI11 refuses:
  // with --json each is one JSON object on stderr, nothing on stdout.
  const CliRun missing = run("rank --scene nowhere.json --trajectories t.json --json");
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(missing.out.empty());
  const auto error = nlohmann::json::parse(missing.err)["error"];
  EXPECT_EQ(error["exit_code"], 2);
  EXPECT_EQ(error["kind"], "bad_input");
  EXPECT_EQ(error["source"], "nowhere.json");
  EXPECT_EQ(error["message"], "cannot open file for reading");
  testing::TempDir dir;
  auto scene = testing::minimal_scene();
  scene["manipulated"]["goal"]["position"] = {3.0, 0.0, 0.82};
  scene["objects"][0]["pose"]["position"] = {3.0, 0.0, 0.375};
  scene["objects"].erase(1);
  const CliRun far = run("scene check " + dir.write("far.json", scene.dump()).string() + " --json");
  EXPECT_EQ(far.code, 3);
  const auto unreachable = nlohmann::json::parse(far.err)["error"];
  EXPECT_EQ(unreachable["kind"], "infeasible");
  EXPECT_EQ(unreachable["field"], "manipulated.goal");
  EXPECT_EQ(unreachable["message"].get<std::string>().rfind("unreachable: ", 0), 0u);
  const CliRun parse = run("fk --robot pr2 --json");
  EXPECT_EQ(parse.code, 2);
  EXPECT_EQ(nlohmann::json::parse(parse.err)["error"]["message"], "--q is required");
  // Without --json, the same line in words.
  EXPECT_EQ(run("rank --scene nowhere.json --trajectories t.json").err, "error: nowhere.json: cannot open file for reading\n");
}

TEST(Cli, MainJobOnTheDefaultScene) {
  const CliRun r = run("--json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_TRUE(doc["goal"]["reachable"].get<bool>());
  EXPECT_EQ(doc["goal"]["q"].size(), 7u);
  EXPECT_EQ(doc["robot"]["name"], "pr2");
  EXPECT_EQ(doc["candidates"].size(), 20u);
  EXPECT_EQ(doc["ranking"]["ranker"], "manual");
  EXPECT_EQ(doc["ranking"]["order"].size(), 20u);
  EXPECT_EQ(doc["sampling"]["status"], "complete");
  const CliRun text = run("run --count 5");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("goal       reachable"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("candidates 5 sampled"), std::string::npos) << text.out;
}

TEST(Cli, SceneCheckExitCodes) {
  testing::TempDir dir;
  auto scene = testing::minimal_scene();
  EXPECT_EQ(run("scene check " + dir.write("ok.json", scene.dump()).string()).code, 0);

  const CliRun syntax = run("scene check " + dir.write("broken.json", "{\"name\": \"x\",\n \"robot\": }").string());
  EXPECT_EQ(syntax.code, 2);
  EXPECT_NE(syntax.err.find("broken.json: invalid JSON at line 2"), std::string::npos) << syntax.err;

  auto far = scene;
  far["manipulated"]["goal"]["position"] = {0.62, 0.12, 2.5};
  const CliRun unreachable = run("scene check " + dir.write("far.json", far.dump()).string());
  EXPECT_EQ(unreachable.code, 3);
  EXPECT_NE(unreachable.err.find("unreachable"), std::string::npos) << unreachable.err;

  auto wrong_count = scene;
  wrong_count["robot"]["start"] = {0.0, 0.1};
  const CliRun count = run("scene check " + dir.write("count.json", wrong_count.dump()).string());
  EXPECT_EQ(count.code, 2);
  EXPECT_NE(count.err.find("count.json: robot.start: expected 7 joint values"), std::string::npos) << count.err;

  auto in_table = scene;
  in_table["objects"].push_back({{"name", "pillar"},
                                 {"shape", {{"type", "box"}, {"size", {0.3, 0.3, 1.0}}}},
                                 {"pose", {{"position", {0.45, -0.4, 1.1}}, {"orientation", {0, 0, 0, 1}}}}});
  const CliRun collision = run("scene check " + dir.write("pillar.json", in_table.dump()).string());
  EXPECT_EQ(collision.code, 2);
  EXPECT_NE(collision.err.find("pillar.json: robot.start (default): the start configuration is in collision"), std::string::npos)
      << collision.err;

  auto into_robot = scene;
  into_robot["objects"][0]["pose"]["position"] = {0.3, 0.0, 0.375};  // the table through the PR2's base
  const CliRun body = run("scene check " + dir.write("body.json", into_robot.dump()).string());
  EXPECT_EQ(body.code, 2);
  EXPECT_NE(body.err.find("body.json: robot.base_pose: the robot's body intersects the scene"), std::string::npos)
      << body.err;

  auto bad_chain = scene;
  bad_chain["robot"]["chain"] = {{"base", "torso_lift_link"}, {"tip", "r_gripper"}};
  const CliRun chain = run("scene check " + dir.write("chain.json", bad_chain.dump()).string());
  EXPECT_EQ(chain.code, 2);
  EXPECT_NE(chain.err.find("chain.json: robot.chain.tip: no link named 'r_gripper'"), std::string::npos) << chain.err;

  const CliRun json = run("scene check --json " + dir.write("ok2.json", scene.dump()).string());
  ASSERT_EQ(json.code, 0) << json.err;
  const auto doc = nlohmann::json::parse(json.out);
  EXPECT_NEAR(doc["goal"]["clearance"]["vertical"].get<double>(), 0.001, 1e-9);
  EXPECT_EQ(doc["goal"]["clearance"]["vertical_surface"], "table");
}

TEST(CliSample, WritesAValidatedTrajectorySet) {
  testing::TempDir dir;
  const auto out = dir.path() / "set.json";
  const CliRun r = run("sample --count 5 --waypoints 20 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(testing::read_text(out));
  EXPECT_EQ(doc["scene"], "kitchen-cup-past-laptop");
  EXPECT_EQ(doc["robot"], "pr2");
  EXPECT_EQ(doc["joint_names"].size(), 7u);
  EXPECT_EQ(doc["status"], "complete");
  ASSERT_EQ(doc["trajectories"].size(), 5u);
  const auto& first = doc["trajectories"][0];
  EXPECT_EQ(first["id"], "c00");
  ASSERT_EQ(first["waypoints"].size(), 20u);
  for (const char* key : {"t", "q", "object", "tool", "elbow", "wrist", "shoulder"})
    EXPECT_TRUE(first["waypoints"][0].contains(key)) << key;
  EXPECT_DOUBLE_EQ(first["duration"].get<double>(), first["waypoints"][19]["t"].get<double>());
  EXPECT_EQ(doc["level_focus"], (nlohmann::json{{"fraction", 0.9}, {"sigma", 1.0}}));
}

TEST(CliSample, JointTrajectoryFormats) {
  testing::TempDir dir;
  const auto out = dir.path() / "timed.json";
  const CliRun r = run("sample --count 2 --quiet --format joint-trajectory --max-acceleration 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(testing::read_text(out));
  EXPECT_EQ(doc["format"], "coactive-joint-trajectories");
  EXPECT_EQ(doc["limits"]["acceleration"], (nlohmann::json{1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0}));
  ASSERT_EQ(doc["trajectories"].size(), 2u);
  for (const auto& t : doc["trajectories"]) {
    EXPECT_EQ(t["samples_in_collision"], 0);
    EXPECT_LE(t["max_tool_deviation"].get<double>(), 1e-3);
    EXPECT_LE(t["largest_acceleration_ratio"].get<double>(), 1.0);
    const auto& message = t["joint_trajectory"];
    EXPECT_EQ(message["joint_names"].size(), 7u);
    EXPECT_EQ(message["header"]["frame_id"], "torso_lift_link");
    EXPECT_EQ(message["points"].front()["velocities"], nlohmann::json(std::vector<double>(7, 0.0)));
    EXPECT_EQ(message["points"].back()["velocities"], nlohmann::json(std::vector<double>(7, 0.0)));
    EXPECT_EQ(message["points"][1]["time_from_start"], (nlohmann::json{{"sec", 0}, {"nanosec", 10000000}}));
  }
  const CliRun yaml = run("sample --count 1 --quiet --format joint-trajectory-yaml");
  ASSERT_EQ(yaml.code, 0) << yaml.err;
  EXPECT_EQ(yaml.out.rfind("# coactive trajectory c00: ", 0), 0u) << yaml.out.substr(0, 200);
  EXPECT_NE(yaml.out.find("\njoint_names:\n- \"r_shoulder_pan_joint\"\n"), std::string::npos);
  const CliRun bad = run("sample --count 1 --quiet --format joint-trajectory --acceleration-scale 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--acceleration-scale: must be a positive number"), std::string::npos) << bad.err;
  // The document names its scene: read back for another scene, it is refused as a set would be.
  const CliRun other = run("rank --scene baxter-checkout --trajectories " + out.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("scene: the trajectories were planned for scene"), std::string::npos) << other.err;
  // Timed so slowly that it would last beyond an hour: refused, not written with overflowed times.
  const CliRun crawl = run("sample --count 1 --quiet --format joint-trajectory --velocity-scale 1e-9 --acceleration-scale 1e-9");
  EXPECT_EQ(crawl.code, 2);
  EXPECT_NE(crawl.err.find("beyond 3600 s"), std::string::npos) << crawl.err;
}

TEST(CliSample, LevelFocusOptions) {
  testing::TempDir dir;
  const auto out = dir.path() / "set.json";
  const CliRun r =
      run("sample --count 3 --quiet --level-focus-fraction 0.5 --level-focus-sigma 0.7 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(out))["level_focus"],
            (nlohmann::json{{"fraction", 0.5}, {"sigma", 0.7}}));
  for (const std::string bad : {"--level-focus-fraction 1.5", "--level-focus-fraction -0.1", "--level-focus-sigma 0",
                                "--level-focus-sigma 11", "--level-focus-sigma nan"}) {
    const CliRun refused = run("sample --count 3 --quiet " + bad);
    EXPECT_EQ(refused.code, 2) << bad;
    EXPECT_NE(refused.err.find(bad.substr(0, bad.find(' '))), std::string::npos) << bad << ": " << refused.err;
    EXPECT_TRUE(refused.out.empty()) << bad;
  }
}

TEST(CliSample, SameBytesWithOneOrTwoThreads) {
  testing::TempDir dir;
  const CliRun one = run("sample --count 6 --seed 3 --threads 1 --quiet");
  const CliRun two = run("sample --count 6 --seed 3 --threads 2 --quiet");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(one.out, two.out);
}

TEST(CliSample, GeometricBaseline) {
  const CliRun r = run("sample --geometric --scene baxter-checkout --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["trajectories"].size(), 1u);
  EXPECT_EQ(doc["trajectories"][0]["id"], "geometric");
  EXPECT_EQ(doc["planner"], "geometric");
}

TEST(CliSample, FailuresAndPartialResults) {
  testing::TempDir dir;
  auto far = testing::minimal_scene();
  far["manipulated"]["goal"]["position"] = {0.62, 0.12, 2.5};
  const CliRun unreachable = run("sample --quiet --count 3 --scene " + dir.write("far.json", far.dump()).string());
  EXPECT_EQ(unreachable.code, 3);
  EXPECT_TRUE(unreachable.out.empty());
  EXPECT_NE(unreachable.err.find("no collision-free configuration reaches the goal"), std::string::npos) << unreachable.err;

  const CliRun budget = run("sample --quiet --count 3 --time-per-trajectory 1e-9");
  EXPECT_EQ(budget.code, 3);
  EXPECT_TRUE(budget.out.empty()) << "nothing is written without --partial";
  EXPECT_NE(budget.err.find("found 0 of 3"), std::string::npos) << budget.err;

  const auto partial_file = dir.path() / "partial.json";
  const CliRun partial = run("sample --quiet --scene baxter-checkout --count 3 --min-separation 5 --partial --out " +
                             partial_file.string());
  EXPECT_EQ(partial.code, 3);
  EXPECT_NE(partial.err.find("(partial set written)"), std::string::npos) << partial.err;
  const auto doc = nlohmann::json::parse(testing::read_text(partial_file));
  EXPECT_EQ(doc["status"], "partial");
  EXPECT_EQ(doc["trajectories"].size(), 1u);

  const auto no_partial_file = dir.path() / "none.json";
  const CliRun no_partial = run("sample --quiet --scene baxter-checkout --count 3 --min-separation 5 --out " +
                                no_partial_file.string());
  EXPECT_EQ(no_partial.code, 3);
  EXPECT_FALSE(std::filesystem::exists(no_partial_file));

  // A start in collision: `scene check` calls the scene inconsistent (2), `sample` cannot plan (3).
  auto colliding = testing::minimal_scene();
  colliding["objects"].push_back({{"name", "pillar"},
                                  {"shape", {{"type", "box"}, {"size", {0.3, 0.3, 1.0}}}},
                                  {"pose", {{"position", {0.45, -0.4, 1.1}}, {"orientation", {0, 0, 0, 1}}}}});
  const auto colliding_file = dir.write("pillar.json", colliding.dump());
  const CliRun start = run("sample --quiet --scene " + colliding_file.string());
  EXPECT_EQ(start.code, 3);
  EXPECT_NE(start.err.find("robot.start (default): cannot plan from a start configuration in collision"), std::string::npos)
      << start.err;
  EXPECT_EQ(run("scene check " + colliding_file.string()).code, 2);

  EXPECT_EQ(run("sample --planner prm").code, 2);
  const CliRun seed = run("sample --seed -1");
  EXPECT_EQ(seed.code, 2);
  EXPECT_NE(seed.err.find("--seed: a seed is a whole number >= 0"), std::string::npos) << seed.err;
  EXPECT_EQ(run("sample --seed 99999999999999999999999").code, 2);
  const CliRun budget_inf = run("sample --time-budget inf");
  EXPECT_EQ(budget_inf.code, 2);
  EXPECT_NE(budget_inf.err.find("--time-budget"), std::string::npos) << budget_inf.err;
  EXPECT_EQ(run("sample --min-separation -1").code, 2);
  EXPECT_EQ(run("sample --threads 100000").code, 2);
  const CliRun waypoints = run("sample --waypoints 1");
  EXPECT_EQ(waypoints.code, 2);
  EXPECT_NE(waypoints.err.find("--waypoints"), std::string::npos) << waypoints.err;
  const CliRun missing = run("sample --scene no-such-scene.json");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no-such-scene.json"), std::string::npos) << missing.err;
}

TEST(CliFeatures, DocsTableIsTheCodesTable) {
  const std::string doc = testing::read_text(std::filesystem::path(COACTIVE_SOURCE_DIR) / "docs" / "features.md");
  const std::string begin = "<!-- generated by `coactive features table --markdown`: do not edit by hand -->\n";
  const std::string end = "<!-- end of generated table -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const CliRun table = run("features table --markdown");
  ASSERT_EQ(table.code, 0);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), table.out)
      << "regenerate the table of docs/features.md with `coactive features table --markdown`";
}

TEST(CliFeatures, FeaturesOfASampledSet) {
  testing::TempDir dir;
  const auto set = dir.path() / "set.json";
  ASSERT_EQ(run("sample --count 4 --quiet --out " + set.string()).code, 0);
  const CliRun raw = run("features --raw --scene default --trajectories " + set.string());
  ASSERT_EQ(raw.code, 0) << raw.err;
  const auto doc = nlohmann::json::parse(raw.out);
  EXPECT_EQ(doc["names"].size(), 271u);
  ASSERT_EQ(doc["features"].size(), 4u);
  EXPECT_EQ(doc["features"]["c00"].size(), 271u);
  EXPECT_FALSE(doc.contains("scaling"));
  // Without --scene, the built-in scene the set names; the same numbers.
  const CliRun named = run("features --raw --trajectories " + set.string());
  ASSERT_EQ(named.code, 0) << named.err;
  EXPECT_EQ(nlohmann::json::parse(named.out)["features"], doc["features"]);
  auto elsewhere = nlohmann::json::parse(testing::read_text(set));
  elsewhere["scene"] = "my-own-kitchen";
  const auto elsewhere_file = dir.write("elsewhere.json", elsewhere.dump());
  const CliRun not_builtin = run("features --trajectories " + elsewhere_file.string());
  EXPECT_EQ(not_builtin.code, 2);
  EXPECT_NE(not_builtin.err.find("scene: the set names scene 'my-own-kitchen', which is not a built-in one: give --scene FILE"),
            std::string::npos)
      << not_builtin.err;
  const CliRun scaled = run("features --scene default --trajectories " + set.string());
  ASSERT_EQ(scaled.code, 0) << scaled.err;
  const auto s = nlohmann::json::parse(scaled.out);
  // Standardised on this set: every dimension has mean 0 over the four trajectories.
  for (std::size_t j = 0; j < 271; ++j) {
    double mean = 0;
    for (const auto& [id, v] : s["features"].items()) mean += v[j].get<double>() / 4.0;
    EXPECT_NEAR(mean, 0.0, 1e-9) << j;
  }
  // The same scaling, saved and applied again, gives the same numbers.
  const auto scaling_file = dir.write("scaling.json", s["scaling"].dump());
  const CliRun again = run("features --scene default --scaling " + scaling_file.string() + " --trajectories " + set.string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["features"], s["features"]);
  // A set for another scene or robot is refused with the field named.
  const CliRun other = run("features --scene baxter-checkout --trajectories " + set.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("scene: the set was planned for scene '"), std::string::npos) << other.err;
  auto document = nlohmann::json::parse(testing::read_text(set));
  const std::string scene_name = document["scene"];
  auto renamed_scene =
      nlohmann::json::parse(testing::read_text(std::filesystem::path(COACTIVE_SOURCE_DIR) / "scenes" / "default.json"));
  renamed_scene["name"] = "another-kitchen";
  const auto renamed = dir.write("renamed.json", renamed_scene.dump());
  for (const std::string command : {"features", "rank"}) {
    const CliRun moved = run(command + " --scene " + renamed.string() + " --trajectories " + set.string());
    EXPECT_EQ(moved.code, 2) << command;
    EXPECT_NE(moved.err.find("scene: the set was planned for scene '" + scene_name +
                             "', not for the scene given ('another-kitchen')"),
              std::string::npos)
        << command << ": " << moved.err;
  }
  auto robot_renamed = document;
  robot_renamed["robot"] = "baxter";
  const auto robot_file = dir.write("robot.json", robot_renamed.dump());
  const CliRun wrong_robot = run("features --scene default --trajectories " + robot_file.string());
  EXPECT_EQ(wrong_robot.code, 2);
  EXPECT_NE(wrong_robot.err.find("robot: the set was planned for robot 'baxter'"), std::string::npos) << wrong_robot.err;
  // Joint names are still checked when a set has no names (sets written by other planners).
  auto anonymous = document;
  anonymous.erase("scene");
  anonymous.erase("robot");
  const auto anonymous_file = dir.write("anonymous.json", anonymous.dump());
  const CliRun unnamed = run("features --raw --scene default --trajectories " + anonymous_file.string());
  EXPECT_EQ(unnamed.code, 0) << unnamed.err;
  EXPECT_EQ(nlohmann::json::parse(unnamed.out)["features"], doc["features"]);
  const CliRun unnamed_other = run("features --scene baxter-checkout --trajectories " + anonymous_file.string());
  EXPECT_EQ(unnamed_other.code, 2);
  EXPECT_NE(unnamed_other.err.find("joint_names: the joints differ"), std::string::npos) << unnamed_other.err;
}

TEST(CliEval, SyntheticDatasetEveryLearnerAndFeedback) {
  testing::TempDir dir;
  testing::write_synthetic_suite(dir);
  for (const std::string learner : {"tpp", "mmp-online", "geometric", "manual", "oracle-svm", "oracle-forest"})
    for (const std::string feedback :
         {"click-one-to-replace-top", "click-one-from-5", "approximate-argmax", "waypoint-correction", "mixed"}) {
      const CliRun r = run("eval --json --iterations 5 --dataset " + dir.path().string() + " --learner " + learner +
                           " --feedback " + feedback + (learner == "mmp-online" ? " --mmp-c 0.1,10" : ""));
      ASSERT_EQ(r.code, 0) << r.err;
      const auto doc = nlohmann::json::parse(r.out);
      EXPECT_EQ(doc["ndcg1"].size(), 5u);
      EXPECT_EQ(doc["ndcg3"].size(), 5u);
      EXPECT_EQ(doc["regret"].size(), 5u);
      for (const char* key : {"learner", "feedback", "setting", "iterations", "mean_ndcg1", "mean_ndcg3", "by_category",
                              "regret_reference", "per_seed", "corrections_failed"})
        EXPECT_TRUE(doc.contains(key)) << key;
      EXPECT_EQ(doc.contains("hindsight"), learner == "mmp-online");
      if (learner == "mmp-online") {
        EXPECT_EQ(doc["hindsight"]["grid"], (nlohmann::json{0.1, 10.0}));
      }
    }
  // A simulated user as the judge, several seeds.
  const CliRun expert = run("eval --json --iterations 3 --seeds 2 --user g2 --feedback mixed --dataset " + dir.path().string());
  ASSERT_EQ(expert.code, 0) << expert.err;
  const auto expert_doc = nlohmann::json::parse(expert.out);
  EXPECT_EQ(expert_doc["user"], "g2");
  EXPECT_EQ(expert_doc["per_seed"].size(), 2u);
  EXPECT_EQ(expert_doc["ndcg1_std"].size(), 3u);
  // A rule user as the judge, and a population prior of two other users.
  const CliRun rules = run("eval --json --iterations 2 --user rules-4 --protocol held-out --setting pretrained "
                           "--population g1,g3 --dataset " + dir.path().string());
  ASSERT_EQ(rules.code, 0) << rules.err;
  const auto rules_doc = nlohmann::json::parse(rules.out);
  EXPECT_EQ(rules_doc["user"], "rules-4");
  EXPECT_EQ(rules_doc["population"], (nlohmann::json{"g1", "g3"}));
  const CliRun bad_rules = run("eval --user rules-four --dataset " + dir.path().string());
  EXPECT_EQ(bad_rules.code, 2);
  EXPECT_NE(bad_rules.err.find("--user: 'rules-four': a rule user is rules-N"), std::string::npos) << bad_rules.err;
  const CliRun bad_population = run("eval --setting pretrained --population g1,nobody --dataset " + dir.path().string());
  EXPECT_EQ(bad_population.code, 2);
  EXPECT_NE(bad_population.err.find("--population"), std::string::npos) << bad_population.err;
  // --split keeps the test scenarios of one split (every one of this suite's is "same").
  const CliRun same = run("eval --json --iterations 2 --split same --dataset " + dir.path().string());
  ASSERT_EQ(same.code, 0) << same.err;
  const auto same_doc = nlohmann::json::parse(same.out);
  EXPECT_EQ(same_doc["split"], "same");
  const CliRun all = run("eval --json --iterations 2 --dataset " + dir.path().string());
  ASSERT_EQ(all.code, 0) << all.err;
  EXPECT_EQ(same_doc["ndcg3"], nlohmann::json::parse(all.out)["ndcg3"]);
  EXPECT_TRUE(nlohmann::json::parse(all.out)["split"].is_null());
  const CliRun none = run("eval --split new-object --dataset " + dir.path().string());
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("--split: no test scenario has the split 'new-object'"), std::string::npos) << none.err;
  const CliRun bogus = run("eval --split sideways --dataset " + dir.path().string());
  EXPECT_EQ(bogus.code, 2);
  EXPECT_NE(bogus.err.find("--split"), std::string::npos) << bogus.err;
  const CliRun nobody = run("eval --user nobody --dataset " + dir.path().string());
  EXPECT_EQ(nobody.code, 2);
  EXPECT_NE(nobody.err.find("--user"), std::string::npos) << nobody.err;
  const CliRun both = run("eval --user expert --user-command cat --dataset " + dir.path().string());
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("either --user or --user-command"), std::string::npos) << both.err;
  const CliRun text = run("eval --iterations 3 --setting pretrained --dataset " + dir.path().string());
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("iteration   nDCG@1   nDCG@3   regret"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("(before any feedback)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("a uniformly random ranking"), std::string::npos) << text.out;
  // The control, the fresh pool, leaving the task out and the other feature set, as JSON.
  const CliRun control = run("eval --json --iterations 2 --protocol fresh-pool --shuffle-labels --setting pretrained "
                             "--pretrain-on other-tasks --features task-conditioned --learner bayes --dataset " +
                             dir.path().string());
  ASSERT_EQ(control.code, 0) << control.err;
  const auto doc = nlohmann::json::parse(control.out);
  EXPECT_EQ(doc["shuffle_labels"], true);
  EXPECT_EQ(doc["pretraining"], "other-tasks");
  EXPECT_EQ(doc["features"], "task-conditioned");
  EXPECT_EQ(doc["rounds"], 4u);
  EXPECT_GT(doc["chance_ndcg1"].get<double>(), 0.0);
  const CliRun bad_set = run("eval --features rich --dataset " + dir.path().string());
  EXPECT_EQ(bad_set.code, 2);
  EXPECT_NE(bad_set.err.find("--features"), std::string::npos) << bad_set.err;
  // train writes a model; rank applies it (and the baselines) to a candidate set.
  const auto model = dir.path() / "model.json";
  const CliRun trained = run("train --iterations 4 --dataset " + dir.path().string() + " --out " + model.string());
  ASSERT_EQ(trained.code, 0) << trained.err;
  const auto saved = nlohmann::json::parse(testing::read_text(model));
  EXPECT_EQ(saved["learner"], "tpp");
  EXPECT_EQ(saved["parameters"]["w"].size(), 271u);
  // MMP-online and Oracle-svm models too; rank says which ranked.
  std::map<std::string, std::string> models = {{"tpp", model.string()}};
  for (const std::string learner : {"mmp-online", "oracle-svm"}) {
    const auto file = dir.path() / (learner + ".json");
    const CliRun r = run("train --json --iterations 4 --learner " + learner + " --mmp-c 0.5 --dataset " + dir.path().string() +
                         " --out " + file.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["learner"], learner);
    const auto written = nlohmann::json::parse(testing::read_text(file));
    EXPECT_EQ(written["learner"], learner);
    EXPECT_EQ(written["parameters"]["w"].size(), 271u);
    if (learner == "mmp-online") {
      EXPECT_EQ(written["parameters"]["c"], 0.5);
    }
    models[learner] = file.string();
  }
  // The new learners, and a model on the task-conditioned features (4 M^2 + 78 (M + 1) = 820
  // weights), which rank recognises by its feature names.
  for (const std::string learner : {"tpp-averaged", "bayes-blocks"}) {
    const auto file = dir.path() / (learner + ".json");
    const CliRun r = run("train --json --iterations 4 --learner " + learner + " --features task-conditioned --dataset " +
                         dir.path().string() + " --out " + file.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto written = nlohmann::json::parse(testing::read_text(file));
    EXPECT_EQ(written["learner"], learner);
    EXPECT_EQ(written["parameters"]["w"].size(), 820u);
    EXPECT_EQ(written["scaling"]["names"][271], "motion.joint_length");
    models[learner] = file.string();
  }
  // The kernel learner: its belief covers the 271 features and 512 random ones.
  {
    const auto file = dir.path() / "bayes-kernel.json";
    const CliRun r = run("train --json --iterations 4 --learner bayes-kernel --dataset " + dir.path().string() + " --out " +
                         file.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto written = nlohmann::json::parse(testing::read_text(file));
    EXPECT_EQ(written["learner"], "bayes-kernel");
    EXPECT_EQ(written["parameters"]["features"]["count"], 512);
    EXPECT_EQ(written["parameters"]["belief"]["w"].size(), 271u + 512u);
    EXPECT_EQ(written["parameters"]["belief"]["covariance"].size(), 783u * 784u / 2u);
    EXPECT_EQ(nlohmann::json::parse(r.out)["updates"], written["parameters"]["belief"]["updates"]);
    models["bayes-kernel"] = file.string();
  }
  // The forest: trained on every training label, saved as dlib's serialisation; rank reads it,
  // explain says why it cannot.
  {
    const auto file = dir.path() / "oracle-forest.json";
    const CliRun r = run("train --json --learner oracle-forest --dataset " + dir.path().string() + " --out " + file.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto written = nlohmann::json::parse(testing::read_text(file));
    EXPECT_EQ(written["learner"], "oracle-forest");
    EXPECT_EQ(written["parameters"]["trees"], 200);
    EXPECT_EQ(written["parameters"]["features"], 271);
    EXPECT_GT(written["parameters"]["forest"].get<std::string>().size(), 1000u);
    models["oracle-forest"] = file.string();
    const std::string candidates = (dir.path() / "t0s1" / "trajectories.json").string();
    const CliRun why = run("explain --scene " + (dir.path() / "t0s1" / "scene.json").string() + " --trajectories " +
                           candidates + " --model " + file.string() + " --a c00 --b c01");
    EXPECT_EQ(why.code, 2);
    EXPECT_NE(why.err.find("not a sum over features"), std::string::npos) << why.err;
  }
  const CliRun no_model = run("train --learner manual --dataset " + dir.path().string() + " --out " + (dir.path() / "m").string());
  EXPECT_EQ(no_model.code, 2);
  EXPECT_NE(no_model.err.find("--learner"), std::string::npos) << no_model.err;
  const std::string set = (dir.path() / "t0s1" / "trajectories.json").string();
  const std::string scene = (dir.path() / "t0s1" / "scene.json").string();
  for (const auto& [learner, file] : models) {
    const CliRun ranked = run("rank --json --scene " + scene + " --trajectories " + set + " --model " + file);
    ASSERT_EQ(ranked.code, 0) << ranked.err;
    EXPECT_EQ(nlohmann::json::parse(ranked.out)["ranker"], learner + " (" + file + ")");
  }
  for (const std::string& how : {"--model " + model.string(), std::string("--learner manual"), std::string("--learner geometric")}) {
    const CliRun ranked = run("rank --json --scene " + scene + " --trajectories " + set + " " + how);
    ASSERT_EQ(ranked.code, 0) << ranked.err;
    const auto doc = nlohmann::json::parse(ranked.out);
    ASSERT_EQ(doc["ranking"].size(), 10u);
    for (std::size_t r = 1; r < 10; ++r)
      EXPECT_GE(doc["ranking"][r - 1]["score"].get<double>(), doc["ranking"][r]["score"].get<double>());
  }
  // explain: the reasons add up to the difference of the two scores rank prints.
  {
    const auto ranked = nlohmann::json::parse(run("rank --json --scene " + scene + " --trajectories " + set + " --model " +
                                                  models["bayes-blocks"]).out);
    const std::string first = ranked["ranking"][0]["id"], last = ranked["ranking"][9]["id"];
    const CliRun why = run("explain --json --scene " + scene + " --trajectories " + set + " --model " + models["bayes-blocks"] +
                           " --a " + first + " --b " + last);
    ASSERT_EQ(why.code, 0) << why.err;
    const auto doc = nlohmann::json::parse(why.out);
    EXPECT_NEAR(doc["difference"].get<double>(),
                ranked["ranking"][0]["score"].get<double>() - ranked["ranking"][9]["score"].get<double>(), 1e-9);
    double total = 0.0;
    for (const auto& g : doc["groups"]) total += g["contribution"].get<double>();
    EXPECT_NEAR(total, doc["difference"].get<double>(), 1e-9);
    EXPECT_EQ(doc["features"], "task-conditioned");
    EXPECT_TRUE(doc["difference_deviation"].is_number());
    EXPECT_FALSE(doc["sentences"].empty());
    // The kernel model's reasons: the linear part by groups and the kernel part, summing to
    // the difference of the scores rank prints.
    const auto by_kernel = nlohmann::json::parse(run("rank --json --scene " + scene + " --trajectories " + set + " --model " +
                                                     models["bayes-kernel"]).out);
    const std::string top = by_kernel["ranking"][0]["id"], bottom = by_kernel["ranking"][9]["id"];
    const CliRun kernel_why = run("explain --json --scene " + scene + " --trajectories " + set + " --model " +
                                  models["bayes-kernel"] + " --a " + top + " --b " + bottom);
    ASSERT_EQ(kernel_why.code, 0) << kernel_why.err;
    const auto kernel_doc = nlohmann::json::parse(kernel_why.out);
    EXPECT_NEAR(kernel_doc["difference"].get<double>(),
                by_kernel["ranking"][0]["score"].get<double>() - by_kernel["ranking"][9]["score"].get<double>(), 1e-9);
    EXPECT_GT(kernel_doc["difference"].get<double>(), 0.0);
    double kernel_total = 0.0;
    bool has_kernel_part = false;
    for (const auto& g : kernel_doc["groups"]) {
      kernel_total += g["contribution"].get<double>();
      has_kernel_part = has_kernel_part || g["group"] == "kernel";
    }
    EXPECT_NEAR(kernel_total, kernel_doc["difference"].get<double>(), 1e-9);
    EXPECT_TRUE(has_kernel_part);
    EXPECT_TRUE(kernel_doc["difference_deviation"].is_number());
    const CliRun text = run("explain --scene " + scene + " --trajectories " + set + " --model " + models["tpp"] + " --a " + first +
                            " --b " + last);
    ASSERT_EQ(text.code, 0) << text.err;
    EXPECT_NE(text.out.find("it prefers"), std::string::npos) << text.out;
    const CliRun missing = run("explain --scene " + scene + " --trajectories " + set + " --model " + models["tpp"] +
                               " --a nowhere --b " + last);
    EXPECT_EQ(missing.code, 2);
    EXPECT_NE(missing.err.find("--a: no trajectory 'nowhere' in the set"), std::string::npos) << missing.err;
  }
  // rank --format joint-trajectory: the candidates themselves, best first, timed for a controller.
  {
    const auto ranking = nlohmann::json::parse(run("rank --json --scene " + scene + " --trajectories " + set).out)["ranking"];
    const auto timed_file = dir.path() / "ranked.json";
    const CliRun timed = run("rank --json --scene " + scene + " --trajectories " + set +
                             " --format joint-trajectory --out " + timed_file.string());
    ASSERT_EQ(timed.code, 0) << timed.err;
    EXPECT_EQ(nlohmann::json::parse(timed.out)["ranking"], ranking);
    const auto doc = nlohmann::json::parse(testing::read_text(timed_file));
    EXPECT_EQ(doc["format"], "coactive-joint-trajectories");
    EXPECT_EQ(doc["ranker"], "manual");
    ASSERT_EQ(doc["trajectories"].size(), ranking.size());
    for (std::size_t r = 0; r < ranking.size(); ++r) {
      EXPECT_EQ(doc["trajectories"][r]["id"], ranking[r]["id"]);
      const auto& points = doc["trajectories"][r]["joint_trajectory"]["points"];
      for (const double v : points.front()["velocities"].get<std::vector<double>>()) EXPECT_EQ(v, 0.0);
      for (const double v : points.back()["velocities"].get<std::vector<double>>()) EXPECT_EQ(v, 0.0);
      EXPECT_LE(doc["trajectories"][r]["largest_velocity_ratio"].get<double>(), 1.0 + 1e-9);
    }
    const CliRun yaml = run("rank --scene " + scene + " --trajectories " + set + " --format joint-trajectory-yaml");
    ASSERT_EQ(yaml.code, 0) << yaml.err;
    EXPECT_EQ(yaml.out.rfind("# coactive trajectory " + ranking[0]["id"].get<std::string>() + ":", 0), 0u) << yaml.out.substr(0, 80);
    const CliRun bad = run("rank --scene " + scene + " --trajectories " + set + " --format joint-trajectory --sample-period 0");
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--sample-period: must be a positive number"), std::string::npos) << bad.err;
  }
  const CliRun wrong_model = run("rank --scene " + scene + " --trajectories " + set + " --model " + set);
  EXPECT_EQ(wrong_model.code, 2);
  // Weights so large that the scores overflow are refused, not printed as non-numbers.
  auto huge = nlohmann::json::parse(testing::read_text(models["tpp"]));
  for (auto& w : huge["parameters"]["w"]) w = 1e308;
  const auto huge_file = dir.write("huge.json", huge.dump());
  const CliRun overflow = run("rank --json --scene " + scene + " --trajectories " + set + " --model " + huge_file.string());
  EXPECT_EQ(overflow.code, 2);
  const auto overflow_error = nlohmann::json::parse(overflow.err)["error"];  // --json: the error as JSON
  EXPECT_EQ(overflow_error["source"], huge_file.string());
  EXPECT_EQ(overflow_error["field"], "parameters.w");
  EXPECT_EQ(overflow_error["message"].get<std::string>().rfind("the model's score of trajectory '", 0), 0u) << overflow.err;
  EXPECT_TRUE(overflow.out.empty());
  // So are scale factors that overflow the features (a file without a clip).
  auto scaled = nlohmann::json::parse(testing::read_text(models["tpp"]));
  scaled["scaling"]["clip"] = nullptr;
  for (auto& f : scaled["scaling"]["scale"]) f = 1e308;
  const auto scaled_file = dir.write("scaled.json", scaled.dump());
  const CliRun beyond = run("rank --json --scene " + scene + " --trajectories " + set + " --model " + scaled_file.string());
  EXPECT_EQ(beyond.code, 2);
  const auto beyond_error = nlohmann::json::parse(beyond.err)["error"];
  EXPECT_EQ(beyond_error["field"], "scaling");
  EXPECT_EQ(beyond_error["message"].get<std::string>().rfind("the scaled features of trajectory '", 0), 0u) << beyond.err;
  const CliRun missing = run("eval --dataset " + (dir.path() / "nothing").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("suite.json: cannot open file"), std::string::npos) << missing.err;
}

TEST(CliDataset, BuildIsDeterministicAndReadable) {
  testing::TempDir dir;
  const std::string args = "dataset build --quiet --json --suite grocery --tasks flower-vase --candidates 6 --seed 4 --out ";
  const CliRun a = run(args + (dir.path() / "a").string());
  ASSERT_EQ(a.code, 0) << a.err;
  const auto doc = nlohmann::json::parse(a.out);
  EXPECT_EQ(doc["tasks"], 1);
  EXPECT_EQ(doc["scenarios"], 5);
  EXPECT_EQ(doc["trajectories"], 30);
  EXPECT_EQ(doc["labeller"], "expert");
  const CliRun b = run(args + (dir.path() / "b").string());
  ASSERT_EQ(b.code, 0) << b.err;
  for (const char* file : {"suite.json", "flower-vase/new-both/trajectories.json", "flower-vase/new-both/labels.json"})
    EXPECT_EQ(testing::read_text(dir.path() / "a" / file), testing::read_text(dir.path() / "b" / file)) << file;
  // The dataset runs through eval, labels from 1 to 5.
  const CliRun eval = run("eval --json --quiet --iterations 2 --dataset " + (dir.path() / "a").string());
  ASSERT_EQ(eval.code, 0) << eval.err;
  const auto labels = nlohmann::json::parse(testing::read_text(dir.path() / "a" / "flower-vase/train-1/labels.json"));
  for (const auto& [id, label] : labels["labels"].items()) {
    EXPECT_GE(label.get<int>(), 1);
    EXPECT_LE(label.get<int>(), 5);
  }
  const CliRun unknown = run("dataset build --suite grocery --labeller nobody --out " + (dir.path() / "c").string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("--labeller"), std::string::npos) << unknown.err;
}

TEST(CliExperiments, CarryOverOnSeveralDatasetsOfOneSuite) {
  testing::TempDir a, b;
  testing::write_synthetic_suite(a);
  testing::write_synthetic_suite(b);
  // The second dataset: another labelling (the labels reversed), as a rebuild with another seed would give.
  for (const std::string id : {"t0s0", "t0s1", "t1s0", "t1s1"}) {
    auto labels = nlohmann::json::parse(testing::read_text(b.path() / id / "labels.json"));
    for (auto& [key, value] : labels["labels"].items()) value = 6 - value.get<int>();
    b.write(id + "/labels.json", labels.dump());
  }
  const auto out = a.path() / "out";
  const CliRun r = run("experiment carry-over --iterations 2 --dataset " + a.path().string() + " --dataset " + b.path().string() +
                       " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("### Carry-over on 2 datasets of suite `synthetic`"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(testing::read_text(out / "carry-over-datasets.json"));
  const auto& manual = summary["tables"]["held_out"][1];
  ASSERT_EQ(manual["label"], "Manual");
  const auto one = nlohmann::json::parse(testing::read_text(out / a.path().filename() / "carry-over.json"));
  const auto two = nlohmann::json::parse(testing::read_text(out / b.path().filename() / "carry-over.json"));
  const double x = one["held_out"][1]["mean_ndcg1"], y = two["held_out"][1]["mean_ndcg1"];
  EXPECT_NEAR(manual["mean"].get<double>(), (x + y) / 2.0, 1e-12);
  EXPECT_NEAR(manual["sd"].get<double>(), std::abs(x - y) / std::sqrt(2.0), 1e-12);
  EXPECT_NE(x, y);  // the reversed labels rank Manual differently
  const CliRun mixed = run("experiment feedback --dataset " + a.path().string() + " --dataset " + b.path().string() + " --out " +
                           out.string());
  EXPECT_EQ(mixed.code, 2);
  EXPECT_NE(mixed.err.find("--dataset: experiment feedback takes one dataset"), std::string::npos) << mixed.err;
}

TEST(CliExperiments, OneExperimentAndTheWholeReport) {
  testing::TempDir dir;
  testing::write_synthetic_suite(dir);
  const auto out = dir.path() / "out";
  const CliRun one = run("experiment feedback --iterations 3 --dataset " + dir.path().string() + " --out " + out.string());
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("### Weaker feedback"), std::string::npos) << one.out;
  const auto data = nlohmann::json::parse(testing::read_text(out / "feedback.json"));
  ASSERT_EQ(data["runs"].size(), 4u);
  EXPECT_EQ(data["runs"][1]["feedback"], "click-one-from-5");
  EXPECT_EQ(data["runs"][3]["feedback"], "approximate-argmax-robot");
  EXPECT_EQ(data["runs"][1]["ndcg1"].size(), 3u);
  EXPECT_EQ(testing::read_text(out / "feedback.svg").rfind("<svg", 0), 0u);
  const auto markdown = dir.path() / "doc" / "results.md";
  std::filesystem::create_directories(markdown.parent_path());
  const auto discussion = dir.write("discussion.md", "## Discussion\n\nTPP learns from improvements.");
  const CliRun report = run("report --quiet --iterations 2 --mmp-c 1 --dataset " + dir.path().string() + " --out " +
                            markdown.string() + " --discussion " + discussion.string());
  ASSERT_EQ(report.code, 0) << report.err;
  const std::string text = testing::read_text(markdown);
  for (const char* section : {"# Results", "## Suite `synthetic`", "### Algorithm comparison", "### Generalization",
                              "### Weaker feedback", "### TPP against the fully supervised Oracle-svm", "### Average regret",
                              "### Waypoint-correction feedback", "### Noisy feedback", "Machine: ", "Time taken: ",
                              "--seed 1"})
    EXPECT_NE(text.find(section), std::string::npos) << section;
  EXPECT_NE(text.find("](results/synthetic-algorithms.svg)"), std::string::npos);
  // The discussion comes last, as written, after the tables.
  const std::string tail = "\n## Discussion\n\nTPP learns from improvements.\n";
  ASSERT_GE(text.size(), tail.size());
  EXPECT_EQ(text.substr(text.size() - tail.size()), tail);
  EXPECT_NE(text.find("The discussion of these results follows the tables."), std::string::npos);
  // A discussion that cannot be read fails before any run, and the document is left as it was.
  const CliRun missing = run("report --quiet --iterations 2 --mmp-c 1 --dataset " + dir.path().string() + " --out " +
                             markdown.string() + " --discussion " + (dir.path() / "nowhere.md").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nowhere.md: --discussion: cannot open file for reading"), std::string::npos) << missing.err;
  EXPECT_EQ(testing::read_text(markdown), text);
  EXPECT_TRUE(std::filesystem::exists(markdown.parent_path() / "results" / "synthetic-regret.svg"));
  const CliRun unknown = run("experiment shout --dataset " + dir.path().string() + " --out " + out.string());
  EXPECT_EQ(unknown.code, 2);
  // The noise experiment: TPP and MMP-online at four noise levels and two margins; the
  // noiseless runs without a margin are the plain eval's.
  const CliRun noise = run("experiment noise --iterations 2 --mmp-c 1 --dataset " + dir.path().string() + " --out " +
                           out.string());
  ASSERT_EQ(noise.code, 0) << noise.err;
  const auto noisy = nlohmann::json::parse(testing::read_text(out / "noise.json"));
  ASSERT_EQ(noisy["runs"].size(), 16u);
  EXPECT_EQ(noisy["runs"][10]["feedback_noise"], 0.5);
  EXPECT_EQ(noisy["runs"][10]["feedback_margin"], 0.5);
  // The margin matters in some noisy run (runs 8 to 15 are runs 0 to 7 with margin 0.5).
  bool margin_matters = false;
  for (std::size_t i = 0; i < 8; ++i)
    if (i % 4 != 0)
      margin_matters = margin_matters || noisy["runs"][i]["feedbacks"] != noisy["runs"][i + 8]["feedbacks"] ||
                       noisy["runs"][i]["ndcg3"] != noisy["runs"][i + 8]["ndcg3"];
  EXPECT_TRUE(margin_matters);
  // The report shares runs between experiments by learner, setting, feedback, noise and margin:
  // its noise runs are the experiment's own.
  const auto reported = nlohmann::json::parse(testing::read_text(markdown.parent_path() / "results" / "synthetic-noise.json"));
  ASSERT_EQ(reported["runs"].size(), noisy["runs"].size());
  for (std::size_t i = 0; i < noisy["runs"].size(); ++i) EXPECT_EQ(reported["runs"][i]["ndcg3"], noisy["runs"][i]["ndcg3"]) << i;
  const CliRun margin_eval =
      run("eval --json --quiet --iterations 2 --feedback-noise 0.5 --feedback-margin 0.5 --dataset " + dir.path().string());
  ASSERT_EQ(margin_eval.code, 0) << margin_eval.err;
  EXPECT_EQ(nlohmann::json::parse(margin_eval.out)["ndcg3"], noisy["runs"][10]["ndcg3"]);
  EXPECT_EQ(nlohmann::json::parse(margin_eval.out)["feedback_margin"], 0.5);
  EXPECT_EQ(noisy["runs"][2]["feedback_noise"], 0.5);
  EXPECT_EQ(noisy["runs"][4]["learner"], "mmp-online");
  const CliRun plain = run("eval --json --quiet --iterations 2 --dataset " + dir.path().string());
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(nlohmann::json::parse(plain.out)["ndcg3"], noisy["runs"][0]["ndcg3"]);
  const CliRun noisy_eval =
      run("eval --json --quiet --iterations 2 --feedback-noise 0.5 --dataset " + dir.path().string());
  ASSERT_EQ(noisy_eval.code, 0) << noisy_eval.err;
  EXPECT_EQ(nlohmann::json::parse(noisy_eval.out)["ndcg3"], noisy["runs"][2]["ndcg3"]);
  EXPECT_EQ(nlohmann::json::parse(noisy_eval.out)["feedback_noise"], 0.5);
  for (const std::string option : {"--feedback-noise", "--feedback-margin"})
    for (const char* bad : {"-1", "nan", "loud"}) {
      const CliRun r = run("eval --quiet " + option + " " + bad + " --dataset " + dir.path().string());
      EXPECT_EQ(r.code, 2) << bad;
      EXPECT_NE(r.err.find(option + ": expected a finite number >= 0, got '" + bad + "'"), std::string::npos) << r.err;
    }
}

TEST(Cli, BrokenUrdfInScene) {
  testing::TempDir dir;
  auto scene = testing::minimal_scene();
  scene["robot"]["model"] = dir.write("arm.urdf", "<robot name='arm'><link name='a'>").string();
  const CliRun r = run("scene check " + dir.write("s.json", scene.dump()).string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("arm.urdf: not a valid URDF"), std::string::npos) << r.err;
}

TEST(Cli, VendorUrdfsLoad) {
  const auto dir = testing::vendor_robots_dir();
  if (!dir) GTEST_SKIP() << "vendor URDFs not found";
  for (const std::string robot : {"pr2/pr2.urdf", "baxter/baxter.urdf"}) {
    const CliRun r = run("robot info --json --robot " + (*dir / robot).string());
    ASSERT_EQ(r.code, 0) << robot << ": " << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["joints"].size(), 7u);
  }
}

}  // namespace
}  // namespace coactive
