#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "coactive/collision/collision_world.h"
#include "coactive/core/random.h"
#include "coactive/core/scene.h"
#include "coactive/learning/baselines.h"
#include "coactive/planning/trajectory.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/mmp.h"
#include "coactive/learning/svm_rank.h"
#include "test_support.h"

namespace coactive {
namespace {

TEST(Tpp, UpdateIsAlgorithmOneByHand) {
  // Two candidates with 3 features; w starts at 0, so both score 0.
  TrajectoryPreferencePerceptron tpp(3);
  Eigen::MatrixXd phi(2, 3);
  phi << 1.0, 0.0, 2.0,  //
      0.0, 1.0, -1.0;
  const CandidateSet set{"task", phi, nullptr};
  EXPECT_EQ(tpp.score(set), Eigen::Vector2d(0, 0));
  // The robot showed candidate 0, the user preferred candidate 1:
  // w = 0 + phi(y_bar) - phi(y_t) = (0, 1, -1) - (1, 0, 2) = (-1, 1, -3).
  tpp.update({"task", phi.row(0).transpose(), phi.row(1).transpose(), "click-one-to-replace-top", nullptr});
  EXPECT_EQ(tpp.weights(), Eigen::Vector3d(-1, 1, -3));
  // Scores: w . phi = (-1 - 6, 1 + 3) = (-7, 4): candidate 1 now ranks first.
  EXPECT_EQ(tpp.score(set), Eigen::Vector2d(-7, 4));
  EXPECT_EQ(rank_by_score(tpp.score(set), 1), (std::vector<std::size_t>{1, 0}));
  // A second feedback adds the next difference: w = (-1, 1, -3) + (1, 0, 2) - (0, 1, -1) = (0, 0, 0).
  tpp.update({"task", phi.row(1).transpose(), phi.row(0).transpose(), "click-one-to-replace-top", nullptr});
  EXPECT_EQ(tpp.weights(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(tpp.updates(), 2u);
}

FeedbackEvent event_of(const Eigen::MatrixXd& candidates, Eigen::Index top, Eigen::Index feedback) {
  return {"task", candidates.row(top).transpose(), candidates.row(feedback).transpose(), "click-one-to-replace-top",
          std::make_shared<const Eigen::MatrixXd>(candidates)};
}

TEST(Mmp, OneDimensionalMarginInClosedForm) {
  // Outputs phi = 0 and phi = 1, the user's y_bar has phi = 1, so L = 1 and the problem is
  // min 0.5 w^2 + C max(0, 1 - w): w = min(C, 1).
  Eigen::MatrixXd candidates(2, 1);
  candidates << 0.0, 1.0;
  for (const double c : {0.25, 0.5, 2.0, 10.0}) {
    MaxMarginPlanning mmp(1, c, 1e-7);
    mmp.update(event_of(candidates, 0, 1));
    EXPECT_NEAR(mmp.weights()[0], std::min(c, 1.0), 1e-4) << "C = " << c;
    EXPECT_EQ(mmp.samples(), 1u);
  }
}

TEST(Mmp, TwoActiveMarginsInClosedForm) {
  // Outputs (0, 0), (1, 0) and y_bar = (0, 1): with a large C both margins are active,
  // w2 >= L = 1 and w2 - w1 >= L = sqrt(2), so w = (1 - sqrt(2), 1) (KKT multipliers
  // 2 - sqrt(2) and sqrt(2) - 1, both positive).
  Eigen::MatrixXd candidates(3, 2);
  candidates << 0.0, 0.0, 1.0, 0.0, 0.0, 1.0;
  MaxMarginPlanning mmp(2, 1000.0, 1e-8);
  mmp.update(event_of(candidates, 0, 2));
  EXPECT_NEAR(mmp.weights()[0], 1.0 - std::sqrt(2.0), 1e-4);
  EXPECT_NEAR(mmp.weights()[1], 1.0, 1e-4);
  // y_bar now ranks first among the candidates.
  const CandidateSet set{"task", candidates, nullptr};
  EXPECT_EQ(rank_by_score(mmp.score(set), 1).front(), 2u);
}

TEST(Mmp, PretrainEqualsUpdatingOneByOne) {
  Rng rng(4);
  std::vector<FeedbackEvent> events;
  for (int e = 0; e < 5; ++e) {
    Eigen::MatrixXd candidates(6, 4);
    for (Eigen::Index i = 0; i < candidates.size(); ++i) candidates.data()[i] = uniform(rng, -1, 1);
    events.push_back(event_of(candidates, e % 6, (e + 3) % 6));
  }
  MaxMarginPlanning online(4, 1.0), batch(4, 1.0), deferred(4, 1.0);
  for (const auto& event : events) online.update(event);
  batch.pretrain(events);
  deferred.set_deferred(true);
  for (const auto& event : events) deferred.update(event);
  EXPECT_EQ(deferred.weights(), Eigen::VectorXd::Zero(4));  // nothing retrained yet
  deferred.set_deferred(false);
  EXPECT_EQ(online.weights(), batch.weights());
  EXPECT_EQ(online.weights(), deferred.weights());
  EXPECT_GT(online.weights().norm(), 0.0);
  // TPP's pre-training is its updates in order.
  TrajectoryPreferencePerceptron a(4), b(4);
  for (const auto& event : events) a.update(event);
  b.pretrain(events);
  EXPECT_EQ(a.weights(), b.weights());
  EXPECT_EQ(b.updates(), 5u);
}

TEST(Mmp, SharedCandidateMatricesGiveTheSameModel) {
  // Events of one scenario share their candidate matrix, whose scores the solver computes once
  // per w; the model must equal the one trained on private copies of the same matrices.
  Rng rng(9);
  std::vector<FeedbackEvent> shared, copied;
  for (int scenario = 0; scenario < 2; ++scenario) {
    auto candidates = std::make_shared<Eigen::MatrixXd>(8, 5);
    for (Eigen::Index i = 0; i < candidates->size(); ++i) candidates->data()[i] = uniform(rng, -1, 1);
    for (int e = 0; e < 4; ++e) {
      FeedbackEvent event{"s" + std::to_string(scenario), candidates->row(e).transpose(),
                          candidates->row(e + 4).transpose(), "click-one-to-replace-top", candidates};
      shared.push_back(event);
      event.candidates = std::make_shared<const Eigen::MatrixXd>(*candidates);
      copied.push_back(event);
    }
  }
  for (const double c : {0.1, 10.0}) {
    MaxMarginPlanning a(5, c), b(5, c);
    a.pretrain(shared);
    b.pretrain(copied);
    EXPECT_EQ(a.weights(), b.weights()) << c;
    EXPECT_GT(a.weights().norm(), 0.0);
  }
}

TEST(FeedbackEvents, JsonRoundTripAndBadInput) {
  Eigen::MatrixXd candidates(2, 3);
  candidates << 1, 2, 3, 4, 5, 6.5;
  const FeedbackEvent event = event_of(candidates, 0, 1);
  const nlohmann::json json = feedback_event_to_json(event);
  const FeedbackEvent back = feedback_event_from_json(JsonField(json, "events.jsonl"), 3);
  EXPECT_EQ(back.context, "task");
  EXPECT_EQ(back.kind, "click-one-to-replace-top");
  EXPECT_EQ(back.phi_top, event.phi_top);
  EXPECT_EQ(back.phi_feedback, event.phi_feedback);
  ASSERT_TRUE(back.candidates);
  EXPECT_EQ(*back.candidates, candidates);
  COACTIVE_EXPECT_INPUT_ERROR(feedback_event_from_json(JsonField(json, "events.jsonl"), 4),
                              "events\\.jsonl: phi_top: expected 4 feature values");
  nlohmann::json extra = json;
  extra["weight"] = 1;
  COACTIVE_EXPECT_INPUT_ERROR(feedback_event_from_json(JsonField(extra, "events.jsonl"), 3), "weight");
}

TEST(Ndcg, HandComputedValues) {
  // Labels of candidates 0..3 and a predicted order 2, 0, 3, 1.
  const std::vector<double> labels = {3, 1, 2, 5};
  const std::vector<std::size_t> order = {2, 0, 3, 1};
  // DCG@3 = 2/log2(2) + 3/log2(3) + 5/log2(4) = 2 + 1.892789 + 2.5; ideal 5, 3, 2:
  // 5 + 3/log2(3) + 2/2 = 5 + 1.892789 + 1.
  const double dcg3 = 2.0 + 3.0 / std::log2(3.0) + 5.0 / 2.0;
  const double idcg3 = 5.0 + 3.0 / std::log2(3.0) + 2.0 / 2.0;
  EXPECT_NEAR(ndcg_at_k(order, labels, 3), dcg3 / idcg3, 1e-15);
  EXPECT_NEAR(ndcg_at_k(order, labels, 1), 2.0 / 5.0, 1e-15);
  EXPECT_NEAR(ndcg_at_k({3, 0, 2, 1}, labels, 3), 1.0, 1e-15);
  // k beyond the set uses all candidates.
  EXPECT_NEAR(ndcg_at_k(order, labels, 10), ndcg_at_k(order, labels, 4), 1e-15);
  EXPECT_EQ(ndcg_at_k(order, {0, 0, 0, 0}, 3), 0.0);
}

TEST(Ranking, NotANumberRanksLast) {
  // Half the scores NaN, in a set large enough for std::sort's unguarded loops.
  Eigen::VectorXd scores(200);
  for (Eigen::Index i = 0; i < scores.size(); ++i)
    scores[i] = i % 2 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(i % 7);
  scores[4] = std::numeric_limits<double>::infinity();
  scores[6] = -std::numeric_limits<double>::infinity();
  const auto order = rank_by_score(scores, 3);
  ASSERT_EQ(order.size(), 200u);
  EXPECT_EQ(order.front(), 4u);
  std::vector<bool> seen(200, false);
  for (std::size_t r = 0; r < order.size(); ++r) {
    ASSERT_FALSE(seen[order[r]]);
    seen[order[r]] = true;
    // The 100 numbers first, in decreasing order, then the 100 NaNs.
    EXPECT_EQ(std::isnan(scores[static_cast<Eigen::Index>(order[r])]), r >= 100) << r;
    if (r > 0 && r < 100) {
      EXPECT_GE(scores[static_cast<Eigen::Index>(order[r - 1])], scores[static_cast<Eigen::Index>(order[r])]);
    }
  }
  EXPECT_EQ(order[99], 6u);
  EXPECT_EQ(rank_by_score(scores, 3), order);
}

TEST(Ranking, TiesAreBrokenBySeedNotByInputOrder) {
  const Eigen::VectorXd scores = Eigen::VectorXd::Zero(8);
  const auto a = rank_by_score(scores, 1), b = rank_by_score(scores, 1), c = rank_by_score(scores, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::vector<std::size_t> identity(8);
  for (std::size_t i = 0; i < 8; ++i) identity[i] = i;
  EXPECT_NE(a, identity);
  // Strict scores are never reordered.
  Eigen::VectorXd strict(4);
  strict << 0.1, 0.4, 0.3, 0.2;
  EXPECT_EQ(rank_by_score(strict, 9), (std::vector<std::size_t>{1, 2, 3, 0}));
}

TEST(Geometric, ShortestJointPathFirst) {
  std::vector<Trajectory> trajectories(3);
  trajectories[0].joint_length = 2.0;
  trajectories[1].joint_length = 1.0;
  trajectories[2].joint_length = 3.0;
  const CandidateSet set{"task", Eigen::MatrixXd::Zero(3, 1), &trajectories};
  EXPECT_EQ(rank_by_score(GeometricRanker().score(set), 0), (std::vector<std::size_t>{1, 0, 2}));
}

Trajectory path_of(const std::vector<Pose>& poses) {
  Trajectory t;
  for (const Pose& p : poses) {
    Waypoint w;
    w.object = p;
    t.waypoints.push_back(w);
  }
  return t;
}

using testing::at;

Scene manual_scene(const std::string& held) {
  Scene scene;
  scene.name = "manual";
  auto object = [&](const std::string& name, Shape shape, Pose pose, const std::string& attribute) {
    SceneObject o;
    o.name = name;
    o.shape = std::move(shape);
    o.pose = pose;
    if (!attribute.empty()) o.attributes = AttributeMask{1} << *scene.vocabulary.index_of(attribute);
    scene.objects.push_back(o);
  };
  object("table", Box{Eigen::Vector3d(2, 2, 0.7)}, at(0, 0, 0.35), "");
  object("person", Cylinder{0.2, 1.7}, at(0, 1.5, 0.85), "human");
  object("vase", Cylinder{0.05, 0.2}, at(0.5, 0, 0.8), "fragile");
  scene.table = "table";
  scene.manipulated.attributes = AttributeMask{1} << *scene.vocabulary.index_of(held);
  return scene;
}

TEST(Manual, PrefersWhatThePaperDescribes) {
  const ManualRanker manual;
  auto rank = [&](const Scene& scene, const std::vector<Trajectory>& set) {
    return rank_by_score(manual.score(CandidateSet{"x", Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(set.size()), 1), &set, &scene}), 0);
  };
  // A liquid: upright beats tilted.
  std::vector<Pose> upright = {at(0, 0, 1), at(0.5, 0, 1), at(1, 0, 1)}, tilted = upright;
  tilted[1].rotate(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX()));
  const Scene liquid = manual_scene("liquid");
  EXPECT_EQ(rank(liquid, {path_of(tilted), path_of(upright)}).front(), 1u);
  // A knife: away from the person beats close to them.
  const Scene sharp = manual_scene("sharp");
  const std::vector<Pose> near_person = {at(0, 0, 1), at(0, 1.2, 1), at(1, 0, 1)}, away = {at(0, 0, 1), at(0, -0.5, 1), at(1, 0, 1)};
  EXPECT_EQ(rank(sharp, {path_of(near_person), path_of(away)}).front(), 1u);
  // Something heavy: around the vase beats over it.
  const Scene heavy = manual_scene("heavy");
  const std::vector<Pose> over = {at(0, 0, 1), at(0.5, 0, 1), at(1, 0, 1)}, around = {at(0, 0, 1), at(0.5, 0.3, 1), at(1, 0, 1)};
  EXPECT_EQ(rank(heavy, {path_of(over), path_of(around)}).front(), 1u);
  // Something fragile: low beats high.
  const Scene fragile = manual_scene("fragile");
  const std::vector<Pose> low = {at(0, 0, 0.8), at(0.5, 0.3, 0.8), at(1, 0, 0.8)}, high = {at(0, 0, 0.8), at(0.5, 0.3, 1.3), at(1, 0, 0.8)};
  EXPECT_EQ(rank(fragile, {path_of(high), path_of(low)}).front(), 1u);
}

TEST(OracleSvm, RecoversAPlantedLinearRanking) {
  // Labels 1..5 from the quintiles of a planted score w* . x on random features.
  Rng rng(4);
  const Eigen::Vector4d w_star(1.0, -2.0, 0.5, 0.0);
  auto make_set = [&](int n) {
    LabelledSet set;
    set.phi.resize(n, 4);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < 4; ++j) set.phi(i, j) = uniform(rng, -1, 1);
    const Eigen::VectorXd truth = set.phi * w_star;
    std::vector<double> sorted(truth.data(), truth.data() + n);
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) {
      const auto rank = std::lower_bound(sorted.begin(), sorted.end(), truth[i]) - sorted.begin();
      set.labels.push_back(1.0 + static_cast<double>(5 * rank / n));
    }
    return set;
  };
  std::vector<LabelledSet> training;
  for (int q = 0; q < 10; ++q) training.push_back(make_set(30));
  const OracleSvm svm(training, 10.0);
  const Eigen::VectorXd w = svm.weights();
  EXPECT_GT(w.normalized().dot(w_star.normalized()), 0.97) << w.transpose();
  const LabelledSet test = make_set(40);
  const auto order = rank_by_score(svm.score(CandidateSet{"test", test.phi, nullptr, nullptr}), 0);
  EXPECT_GT(ndcg_at_k(order, test.labels, 3), 0.95);
}

TEST(Model, SavedTppLoadsBackAndRefusesOtherLayouts) {
  TrajectoryPreferencePerceptron tpp(2);
  tpp.set_weights(Eigen::Vector2d(0.5, -2.0));
  Eigen::MatrixXd rows(2, 2);
  rows << 1, 2, 3, 5;
  const FeatureScaling scaling = FeatureScaling::fit(rows, {"a", "b"});
  const nlohmann::json saved = save_model(tpp, scaling);
  EXPECT_EQ(saved["version"], kModelFormatVersion);
  FeatureScaling loaded_scaling;
  const auto loaded = load_tpp_model(JsonField(saved, "model.json"), {"a", "b"}, loaded_scaling);
  EXPECT_EQ(loaded->weights(), tpp.weights());
  EXPECT_EQ(loaded_scaling.offset, scaling.offset);
  COACTIVE_EXPECT_INPUT_ERROR(load_tpp_model(JsonField(saved, "model.json"), {"a", "c"}, loaded_scaling),
                              "model\\.json: scaling\\.names: the feature names differ");
  nlohmann::json other = saved;
  other["version"] = 99;
  COACTIVE_EXPECT_INPUT_ERROR(load_tpp_model(JsonField(other, "model.json"), {"a", "b"}, loaded_scaling),
                              "model\\.json: version: this build reads model version 1");
}

TEST(Model, EverySavedLearnerRanksAsItDidWhenLoaded) {
  Eigen::MatrixXd rows(3, 2);
  rows << 1, 2, 3, 5, -1, 0.5;
  const FeatureScaling scaling = FeatureScaling::fit(rows, {"a", "b"});
  const Eigen::MatrixXd phi = scaling.apply_rows(rows);
  const CandidateSet set{"x", phi, nullptr, nullptr};
  // An MMP-online model trained on one feedback, and an Oracle-svm on labels.
  MaxMarginPlanning mmp(2, 1.0);
  auto candidates = std::make_shared<Eigen::MatrixXd>(phi);
  mmp.update({"x", phi.row(0).transpose(), phi.row(1).transpose(), "click-one-to-replace-top", candidates});
  ASSERT_GT(mmp.weights().norm(), 0.0);
  const OracleSvm oracle({LabelledSet{phi, {1.0, 5.0, 3.0}}});
  ASSERT_GT(oracle.weights().norm(), 0.0);
  TrajectoryPreferencePerceptron tpp(2);
  tpp.set_weights(Eigen::Vector2d(0.5, -2.0));
  for (const Learner* learner : std::initializer_list<const Learner*>{&tpp, &mmp, &oracle}) {
    const nlohmann::json saved = save_model(*learner, scaling);
    FeatureScaling loaded_scaling;
    const auto loaded = load_model(JsonField(saved, "model.json"), {"a", "b"}, loaded_scaling);
    EXPECT_EQ(loaded->name(), learner->name());
    EXPECT_EQ(loaded->score(CandidateSet{"x", loaded_scaling.apply_rows(rows), nullptr, nullptr}), learner->score(set))
        << learner->name();
    EXPECT_EQ(loaded->parameters()["w"], saved["parameters"]["w"]);
  }
  // The server's sessions are TPPs: load_tpp_model refuses the others, naming the learner.
  FeatureScaling unused;
  COACTIVE_EXPECT_INPUT_ERROR(load_tpp_model(JsonField(save_model(mmp, scaling), "m.json"), {"a", "b"}, unused),
                              "m\\.json: learner: expected a model of \"tpp\", got \"mmp-online\"");
  nlohmann::json manual = save_model(ManualRanker(), scaling);
  COACTIVE_EXPECT_INPUT_ERROR(load_model(JsonField(manual, "m.json"), {"a", "b"}, unused), "m\\.json: learner: expected a model of");
}

}  // namespace
}  // namespace coactive
