// Oracle-forest: a random forest over phi trained on labelled sets. It ranks a preference no
// linear score can (against Oracle-svm on the same labels), learns within a set and not the
// sets' levels, is the same forest whatever the run, and saves and loads bit for bit.
#include <gtest/gtest.h>

#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/forest_ranking.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/svm_rank.h"
#include "test_support.h"

namespace coactive {
namespace {

/// A labelled set of `n` random points in [-2, 2]^2, the label 5 - |p|^2 plus `offset` (closer
/// to the origin is better: no w . phi orders it).
LabelledSet ring_set(Rng& rng, int n, double offset) {
  LabelledSet set;
  set.phi.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    set.phi(i, 0) = uniform(rng, -2, 2);
    set.phi(i, 1) = uniform(rng, -2, 2);
    set.labels.push_back(5.0 - set.phi.row(i).squaredNorm() + offset);
  }
  return set;
}

double mean_ndcg1(const Learner& learner, const std::vector<LabelledSet>& sets) {
  double sum = 0.0;
  for (const LabelledSet& set : sets) {
    std::vector<double> gains;
    for (const double label : set.labels) gains.push_back(label - 1.0);  // 5 - 8 + offset >= -3: positive gains
    const Eigen::VectorXd scores = learner.score(CandidateSet{"x", set.phi, nullptr});
    sum += ndcg_at_k(rank_by_score(scores, 1), gains, 1);
  }
  return sum / static_cast<double>(sets.size());
}

TEST(OracleForest, RanksAPreferenceNoLinearScoreCan) {
  Rng rng(3);
  std::vector<LabelledSet> training, test;
  // Sets of very different levels: only the order within a set is to be learned.
  for (int k = 0; k < 20; ++k) training.push_back(ring_set(rng, 30, 4.0 * (k % 3)));
  for (int k = 0; k < 50; ++k) test.push_back(ring_set(rng, 30, 4.0));
  const OracleForest forest(training);
  const OracleSvm svm(training);
  const double forest_ndcg = mean_ndcg1(forest, test), svm_ndcg = mean_ndcg1(svm, test);
  // Measured: 0.998 against 0.358. The forest's top is near the origin, a linear score's at a
  // side of the square.
  EXPECT_GT(forest_ndcg, 0.93) << forest_ndcg;
  EXPECT_LT(svm_ndcg, 0.75) << svm_ndcg;
  // A set's scores: the candidate nearest the origin on top.
  LabelledSet probe;
  probe.phi.resize(3, 2);
  probe.phi << 0.05, -0.1,  //
      1.5, 1.5,              //
      -1.9, 0.2;
  const Eigen::VectorXd scores = forest.score(CandidateSet{"x", probe.phi, nullptr});
  EXPECT_GT(scores[0], scores[1]);
  EXPECT_GT(scores[0], scores[2]);
}

TEST(OracleForest, TheSameSetsGiveTheSameForestAndItSavesAndLoadsBitForBit) {
  Rng rng(5);
  std::vector<LabelledSet> training;
  for (int k = 0; k < 6; ++k) training.push_back(ring_set(rng, 25, 0.0));
  const OracleForest a(training), b(training);
  const LabelledSet test = ring_set(rng, 40, 0.0);
  const CandidateSet set{"x", test.phi, nullptr};
  const Eigen::VectorXd scores = a.score(set);
  EXPECT_EQ(scores, b.score(set));
  EXPECT_GT(scores.maxCoeff() - scores.minCoeff(), 1.0);  // a real score, not a constant
  // Another seed: another forest.
  ForestOptions other;
  other.seed = "another";
  EXPECT_NE(OracleForest(training, other).score(set), scores);
  // Saved with its scaling, loaded through load_any_model: the same scores.
  const std::vector<std::string> names = {"f0", "f1"};
  const FeatureScaling scaling = FeatureScaling::fit(test.phi, names);
  const nlohmann::json saved = save_model(a, scaling);
  EXPECT_EQ(saved["learner"], "oracle-forest");
  FeatureScaling restored_scaling;
  const auto restored = load_any_model(JsonField(saved, "model.json"), names, restored_scaling);
  EXPECT_EQ(restored->name(), "oracle-forest");
  EXPECT_EQ(restored->score(set), scores);
  EXPECT_EQ(restored->parameters(), a.parameters());
  // A copy scores the same; update() learns nothing.
  auto copy = restored->clone();
  copy->update({"x", test.phi.row(0).transpose(), test.phi.row(1).transpose(), "click-one-to-replace-top", nullptr});
  EXPECT_EQ(copy->score(set), scores);
}

TEST(OracleForest, ABadSavedForestIsBadInputNamingItsField) {
  Rng rng(7);
  const OracleForest forest({ring_set(rng, 25, 0.0)});
  const std::vector<std::string> names = {"f0", "f1"};
  const LabelledSet fitted = ring_set(rng, 10, 0.0);
  const FeatureScaling scaling = FeatureScaling::fit(fitted.phi, names);
  FeatureScaling restored;
  const nlohmann::json saved = save_model(forest, scaling);
  auto expect_bad = [&](nlohmann::json model, const std::string& field) {
    try {
      load_any_model(JsonField(model, "model.json"), names, restored);
      ADD_FAILURE() << "accepted " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  nlohmann::json truncated = saved;
  truncated["parameters"]["forest"] = saved["parameters"]["forest"].get<std::string>().substr(0, 40);
  expect_bad(truncated, "parameters.forest");
  nlohmann::json wider = saved;
  wider["parameters"]["features"] = 3;
  expect_bad(wider, "parameters.features");
  nlohmann::json extra = saved;
  extra["parameters"]["depth"] = 3;
  expect_bad(extra, "parameters.depth");
  // Trained on two features, asked to score three.
  EXPECT_THROW(forest.score(CandidateSet{"x", Eigen::MatrixXd::Zero(4, 3), nullptr}), InputError);
  // Not a learner of the factory: made by its trainer.
  EXPECT_TRUE(trained_on_labels("oracle-forest"));
  EXPECT_EQ(train_on_labels("oracle-forest", {ring_set(rng, 10, 0.0)})->name(), "oracle-forest");
  EXPECT_THROW(train_on_labels("tpp", {}), InputError);
}

}  // namespace
}  // namespace coactive
