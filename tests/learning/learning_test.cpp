#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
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
  tpp.update({"task", phi.row(0).transpose(), phi.row(1).transpose(), "click-one-to-replace-top"});
  EXPECT_EQ(tpp.weights(), Eigen::Vector3d(-1, 1, -3));
  // Scores: w . phi = (-1 - 6, 1 + 3) = (-7, 4): candidate 1 now ranks first.
  EXPECT_EQ(tpp.score(set), Eigen::Vector2d(-7, 4));
  EXPECT_EQ(rank_by_score(tpp.score(set), 1), (std::vector<std::size_t>{1, 0}));
  // A second feedback adds the next difference: w = (-1, 1, -3) + (1, 0, 2) - (0, 1, -1) = (0, 0, 0).
  tpp.update({"task", phi.row(1).transpose(), phi.row(0).transpose(), "click-one-to-replace-top"});
  EXPECT_EQ(tpp.weights(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(tpp.updates(), 2u);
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

}  // namespace
}  // namespace coactive
