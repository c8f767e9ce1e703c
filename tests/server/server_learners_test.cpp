// Sessions that learn with each of the learners that keep a linear score (tpp, tpp-averaged,
// bayes, bayes-blocks, bayes-active) and on either feature set: the server's model is the
// library's learner fed the feedback's feature pairs, restarts and replays reproduce it, a
// session started from a saved Bayesian model carries its belief, and bad choices are refused.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/core/json_input.h"
#include "coactive/core/scene.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/learning/scaling.h"
#include "coactive/planning/trajectory.h"
#include "coactive/robot/robot_model.h"
#include "test_support.h"

// Last: it pulls in <httplib.h> (see there).
#include "running_server.h"

namespace coactive {
namespace {

using namespace server_testing;

json create_with(Running& server, const json& extra, int expected = 201) {
  json body = {{"user", "lea"}, {"scene", "default"}, {"candidates", 10}, {"seed", 3}};
  body.update(extra);
  const auto r = server.post("/api/sessions", body);
  EXPECT_EQ(r.first, expected) << r.second.dump();
  return r.second;
}

/// The features (scaled by the session model's scaling) of task 0's candidates, computed here
/// from the trajectories the server serves: an independent path to the rows the server learns from.
struct LocalFeatures {
  Eigen::MatrixXd phi;
  std::vector<std::string> ids;
  std::vector<std::string> groups;
  Eigen::Index row(const std::string& id) const {
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == id) return static_cast<Eigen::Index>(i);
    ADD_FAILURE() << "no candidate " << id;
    return 0;
  }
};

LocalFeatures local_features(Running& server, const std::string& id, const json& model, FeatureSet set) {
  const Scene scene = builtin_scene("default");
  const RobotModel robot = RobotModel::load(scene.robot, scene.source);
  const CollisionWorld world(scene, robot);
  const json task = server.call("GET", "/api/sessions/" + id + "/tasks/0?trajectories=1").second;
  const json document = {{"joint_names", task["joint_names"]}, {"trajectories", task["trajectories"]}};
  const std::vector<Trajectory> trajectories = trajectories_from_json(JsonField(document, "served"), world);
  LocalFeatures out;
  for (const Trajectory& t : trajectories) out.ids.push_back(t.id);
  std::vector<std::string> names;
  for (const FeatureInfo& info : feature_table(scene.vocabulary, set)) {
    names.push_back(info.name);
    out.groups.push_back(info.group);
  }
  const FeatureScaling scaling = FeatureScaling::from_json(JsonField(model["scaling"], "model", "scaling"), names);
  out.phi = scaling.apply_rows(extend_features(candidate_features(world, trajectories, FeatureOptions{}), scene, trajectories, set));
  return out;
}

Eigen::VectorXd vector_of(const json& values) {
  const std::vector<double> v = values.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

TEST(ServerLearners, EveryLinearLearnerLearnsInASessionAndSurvivesARestart) {
  testing::TempDir dir;
  const auto db = dir.path() / "learners.db";
  std::map<std::string, std::pair<std::string, json>> sessions;  // learner -> (id, ranking)
  {
    Running server(db);
    for (const std::string learner : {"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active"}) {
      SCOPED_TRACE(learner);
      const json created = create_with(server, {{"learner", learner}});
      const std::string id = created["id"];
      const json session = server.call("GET", "/api/sessions/" + id).second;
      EXPECT_EQ(session["learner"], learner);
      EXPECT_EQ(session["features"], "paper");
      EXPECT_EQ(session["started_from_model"], false);
      // Feedback on the last shown candidate, twice: the model version counts the updates.
      std::vector<std::pair<std::string, std::string>> pairs;  // (top, chosen)
      for (int i = 0; i < 2; ++i) {
        const json shown = ranking(server, id);
        const std::string top = shown.front()["id"], chosen = shown.back()["id"];
        const auto r = server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}});
        ASSERT_EQ(r.first, 200) << r.second.dump();
        EXPECT_EQ(r.second["previous_top"], top);
        pairs.emplace_back(top, chosen);
      }
      EXPECT_EQ(server.call("GET", "/api/sessions/" + id).second["model_version"], 2);
      const json model = server.call("GET", "/api/sessions/" + id + "/model").second["model"];
      EXPECT_EQ(model["learner"], learner);

      // The library's learner of the same name, fed the same pairs of rows, ends with the same weights.
      const LocalFeatures local = local_features(server, id, model, FeatureSet::kPaper);
      LearnerSettings settings;
      settings.feature_groups = local.groups;
      std::unique_ptr<Learner> reference = make_linear_learner(learner, settings);
      for (const auto& [top, chosen] : pairs) {
        FeedbackEvent event;
        event.context = "default";
        event.kind = "rerank";
        event.phi_top = local.phi.row(local.row(top)).transpose();
        event.phi_feedback = local.phi.row(local.row(chosen)).transpose();
        reference->update(event);
      }
      const Eigen::VectorXd served_w = vector_of(model["parameters"]["w"]);
      const Eigen::VectorXd reference_w = reference->linear_weights();
      ASSERT_EQ(served_w.size(), reference_w.size());
      EXPECT_LT((served_w - reference_w).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + reference_w.lpNorm<Eigen::Infinity>()));

      // What a ranking says besides the score: a Bayesian belief's deviation of each score, and
      // for bayes-active the information each comparison with the top would give.
      const json shown = ranking(server, id);
      const bool bayes = learner.rfind("bayes", 0) == 0;
      const bool active = learner == "bayes-active";
      double best = -1e300;
      for (const json& entry : shown) best = std::max(best, entry["score"].get<double>());
      EXPECT_DOUBLE_EQ(shown.front()["score"].get<double>(), best);  // the proposed trajectory scores highest
      for (std::size_t r = 0; r < shown.size(); ++r) {
        EXPECT_EQ(shown[r].contains("score_sd"), bayes) << shown[r].dump();
        if (bayes) {
          EXPECT_GT(shown[r]["score_sd"].get<double>(), 0.0);
        }
        EXPECT_EQ(shown[r].contains("information_bits"), active && r > 0) << shown[r].dump();
        if (active && r > 1) {
          EXPECT_GE(shown[r - 1]["information_bits"].get<double>(), shown[r]["information_bits"].get<double>());
        }
      }
      if (active) {
        // The order after the top is the library's information gain against it.
        auto* belief = dynamic_cast<BayesianPreferenceLearner*>(reference.get());
        ASSERT_NE(belief, nullptr);
        const CandidateSet set{"default", local.phi};
        const Eigen::VectorXd gain = belief->information_gain(set, static_cast<std::size_t>(local.row(shown.front()["id"])));
        for (std::size_t r = 1; r < shown.size(); ++r)
          EXPECT_NEAR(shown[r]["information_bits"].get<double>(), gain[local.row(shown[r]["id"])], 1e-9);
      }
      EXPECT_EQ(server.call("GET", "/api/sessions/" + id + "/replay").second["equal"], true);
      sessions[learner] = {id, shown};
    }
  }
  Running server(db);
  for (const auto& [learner, entry] : sessions) {
    SCOPED_TRACE(learner);
    EXPECT_EQ(server.call("GET", "/api/sessions/" + entry.first).second["learner"], learner);
    EXPECT_EQ(ranking(server, entry.first), entry.second);  // bit for bit
    EXPECT_EQ(server.call("GET", "/api/sessions/" + entry.first + "/replay").second["equal"], true);
  }
}

TEST(ServerLearners, ASessionStartedFromABayesianModelCarriesItsBelief) {
  testing::TempDir dir;
  Running server(dir.path() / "prior.db");
  // A population's model: a Bayesian session taught a little.
  const std::string a = create_with(server, {{"learner", "bayes-blocks"}})["id"];
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(server.post("/api/sessions/" + a + "/tasks/0/rerank", {{"chosen", ranking(server, a).back()["id"]}}).first, 200);
  const json taught = ranking(server, a);
  auto file = server.client().Get(("/api/sessions/" + a + "/model/export").c_str());
  ASSERT_TRUE(file);
  const json exported = json::parse(file->body);
  EXPECT_EQ(exported["learner"], "bayes-blocks");

  // A new user's session starts from it: the learner is the model's, and the belief (means and
  // deviations, not only the weights) is where the population left it.
  const json created = create_with(server, {{"user", "new"}, {"model", exported}});
  const std::string b = created["id"];
  const json session = server.call("GET", "/api/sessions/" + b).second;
  EXPECT_EQ(session["learner"], "bayes-blocks");
  EXPECT_EQ(session["started_from_model"], true);
  EXPECT_EQ(session["model_version"], 0);
  EXPECT_EQ(ranking(server, b), taught);
  // It adapts away from it with the new user's feedback, and undo returns to the prior.
  ASSERT_EQ(server.post("/api/sessions/" + b + "/tasks/0/rerank", {{"chosen", taught.back()["id"]}}).first, 200);
  EXPECT_NE(ranking(server, b), taught);
  ASSERT_EQ(server.call("POST", "/api/sessions/" + b + "/undo").first, 200);
  EXPECT_EQ(ranking(server, b), taught);

  // The model's learner decides: naming another is refused, naming the same is accepted.
  const auto before = counts(server.store());
  expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", exported}, {"learner", "tpp"}}), 400, "learner");
  expect_error(server.post("/api/sessions", {{"scene", "default"}, {"model", exported}, {"features", "task-conditioned"}}),
               400, "features");
  EXPECT_EQ(counts(server.store()), before);
  create_with(server, {{"model", exported}, {"learner", "bayes-blocks"}, {"features", "paper"}});
}

TEST(ServerLearners, BadLearnerAndFeatureChoicesAreRefusedAndStoreNothing) {
  testing::TempDir dir;
  Running server(dir.path() / "bad.db");
  const auto before = counts(server.store());
  for (const json& learner : {json("mmp-online"), json("bayes-kernel"), json("manual"), json("oracle-svm"),
                              json("oracle-forest"), json("perceptron"), json(""), json(3)}) {
    SCOPED_TRACE(learner.dump());
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"learner", learner}}), 400, "learner");
  }
  for (const json& features : {json("paper+"), json(""), json(true)}) {
    SCOPED_TRACE(features.dump());
    expect_error(server.post("/api/sessions", {{"scene", "default"}, {"features", features}}), 400, "features");
  }
  EXPECT_EQ(counts(server.store()), before);
}

TEST(ServerLearners, TaskConditionedFeaturesInASession) {
  testing::TempDir dir;
  Running server(dir.path() / "conditioned.db");
  const std::string id = create_with(server, {{"learner", "bayes-blocks"}, {"features", "task-conditioned"}})["id"];
  const json session = server.call("GET", "/api/sessions/" + id).second;
  EXPECT_EQ(session["features"], "task-conditioned");
  const json shown = ranking(server, id);
  const std::string top = shown.front()["id"], chosen = shown.back()["id"];
  ASSERT_EQ(server.post("/api/sessions/" + id + "/tasks/0/rerank", {{"chosen", chosen}}).first, 200);
  const json model = server.call("GET", "/api/sessions/" + id + "/model").second["model"];
  const Scene scene = builtin_scene("default");
  const std::size_t m = scene.vocabulary.size();
  EXPECT_EQ(model["scaling"]["names"].size(), 4 * m * m + 78 * (m + 1));

  // The weights are the library's block-prior learner after the one pair of task-conditioned rows.
  const LocalFeatures local = local_features(server, id, model, FeatureSet::kTaskConditioned);
  LearnerSettings settings;
  settings.feature_groups = local.groups;
  auto reference = make_linear_learner("bayes-blocks", settings);
  FeedbackEvent event;
  event.phi_top = local.phi.row(local.row(top)).transpose();
  event.phi_feedback = local.phi.row(local.row(chosen)).transpose();
  reference->update(event);
  const Eigen::VectorXd served_w = vector_of(model["parameters"]["w"]);
  ASSERT_EQ(served_w.size(), reference->linear_weights().size());
  EXPECT_LT((served_w - reference->linear_weights()).lpNorm<Eigen::Infinity>(), 1e-9);

  // Explanations name the held-attribute copies and give the belief's deviation of the difference.
  const json why = server.call("GET", "/api/sessions/" + id + "/tasks/0/explain?a=" + chosen + "&b=" + top).second;
  ASSERT_TRUE(why.contains("groups")) << why.dump();
  EXPECT_TRUE(why["difference_deviation"].is_number()) << why.dump();
  bool held = false;
  for (const json& group : why["groups"]) held = held || group["group"].get<std::string>().rfind("held-", 0) == 0;
  EXPECT_TRUE(held) << why.dump();
  EXPECT_NEAR(why["difference"].get<double>(),
              (local.phi.row(local.row(chosen)) - local.phi.row(local.row(top))).dot(served_w), 1e-9);
}

}  // namespace
}  // namespace coactive
