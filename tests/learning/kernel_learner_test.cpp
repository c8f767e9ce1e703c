// The kernel (random Fourier feature) Bayesian learner: its feature map against the RBF kernel
// in closed form, its update against the Bayesian learner fed the expanded features, a
// preference no linear score can carry, explanations and saved models.
#include <cmath>

#include <gtest/gtest.h>

#include "coactive/core/random.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/kernel_learner.h"
#include "test_support.h"

namespace coactive {
namespace {

FeedbackEvent pair_event(const Eigen::VectorXd& top, const Eigen::VectorXd& feedback) {
  return {"task", top, feedback, "click-one-to-replace-top", nullptr};
}

TEST(RandomFourierFeatures, InnerProductsApproachTheGaussianKernel) {
  RandomFourierFeatures random;
  random.count = 20000;
  random.length_scale = 1.5;
  random.variance = 2.0;
  KernelPreferenceLearner learner(std::vector<std::string>(3, "g"), random);
  Eigen::MatrixXd points(4, 3);
  points << 0, 0, 0,  //
      1, 0, 0,        //
      0.5, -1, 2,     //
      3, 3, 3;
  const Eigen::MatrixXd z = learner.expand(points).rightCols(20000);
  for (Eigen::Index a = 0; a < points.rows(); ++a)
    for (Eigen::Index b = 0; b < points.rows(); ++b) {
      const double distance2 = (points.row(a) - points.row(b)).squaredNorm();
      const double kernel = 2.0 * std::exp(-distance2 / (2.0 * 1.5 * 1.5));
      // Monte Carlo with 20000 features: standard error about 2 / sqrt(20000) = 0.014.
      EXPECT_NEAR(z.row(a).dot(z.row(b)), kernel, 0.05) << a << " " << b;
    }
  // The input features come first, unchanged.
  EXPECT_EQ(learner.expand(points).leftCols(3), points);
}

TEST(RandomFourierFeatures, TheSameSeedDrawsTheSameFeaturesAndTheDefaultScaleIsTheRootOfTheDimension) {
  const std::vector<std::string> groups(9, "g");
  const KernelPreferenceLearner a(groups, RandomFourierFeatures{}), b(groups, RandomFourierFeatures{});
  RandomFourierFeatures other;
  other.seed = 7;
  const KernelPreferenceLearner c(groups, other);
  const Eigen::MatrixXd points = Eigen::MatrixXd::Ones(1, 9);
  EXPECT_EQ(a.expand(points), b.expand(points));
  EXPECT_NE(a.expand(points), c.expand(points));
  EXPECT_EQ(a.random_features().length_scale, 3.0);
  EXPECT_EQ(a.expand(points).cols(), 9 + 512);
}

TEST(KernelLearner, UpdateIsTheBayesianStepOnTheExpandedFeatures) {
  const std::vector<std::string> groups = {"arm", "arm", "object"};
  RandomFourierFeatures random;
  random.count = 16;
  KernelPreferenceLearner kernel(groups, random);
  // The reference: the Bayesian learner over [phi, z(phi)] with the block prior on phi and
  // unit variance on z, fed the expanded vectors.
  BayesianPreferenceOptions options = block_prior(groups);
  options.prior_variance.conservativeResize(3 + 16);
  options.prior_variance.tail(16).setOnes();
  BayesianPreferenceLearner reference(options);
  Rng rng(3);
  Eigen::MatrixXd phi(6, 3);
  for (Eigen::Index r = 0; r < phi.rows(); ++r)
    for (Eigen::Index c = 0; c < 3; ++c) phi(r, c) = standard_normal(rng);
  const Eigen::MatrixXd expanded = kernel.expand(phi);
  for (int k = 0; k < 5; ++k) {
    kernel.update(pair_event(phi.row(k).transpose(), phi.row(k + 1).transpose()));
    reference.update(pair_event(expanded.row(k).transpose(), expanded.row(k + 1).transpose()));
  }
  const CandidateSet set{"x", phi, nullptr};
  const CandidateSet expanded_set{"x", expanded, nullptr};
  const Eigen::VectorXd difference = kernel.score(set) - reference.score(expanded_set);
  EXPECT_LT(difference.lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((kernel.score_deviation(set) - reference.score_deviation(expanded_set)).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(kernel.belief().updates(), 5u);
}

/// Fraction of pairs of `points` that `score` orders as -|p|^2 does (closer to the origin better).
double pairwise_agreement(const Eigen::VectorXd& score, const Eigen::MatrixXd& points) {
  double agree = 0.0, pairs = 0.0;
  for (Eigen::Index a = 0; a < points.rows(); ++a)
    for (Eigen::Index b = a + 1; b < points.rows(); ++b) {
      const double truth = points.row(b).squaredNorm() - points.row(a).squaredNorm();
      if (truth == 0.0) continue;
      pairs += 1.0;
      if ((score[a] - score[b]) * truth > 0.0) agree += 1.0;
    }
  return agree / pairs;
}

TEST(KernelLearner, LearnsAPreferenceNoLinearScoreCanRank) {
  // The user prefers trajectories whose two features are closest to 0: s = -|phi|^2, which no
  // w . phi orders (any linear score prefers one side). The learner sees coactive feedback only:
  // of two random candidates, the one the user prefers.
  const std::vector<std::string> groups = {"g", "g"};
  RandomFourierFeatures random;
  random.length_scale = 1.0;
  KernelPreferenceLearner kernel(groups, random);
  BayesianPreferenceLearner linear(block_prior(groups));
  Rng rng(11);
  auto draw = [&] { return Eigen::Vector2d(uniform(rng, -2, 2), uniform(rng, -2, 2)); };
  for (int k = 0; k < 150; ++k) {
    Eigen::Vector2d a = draw(), b = draw();
    if (a.squaredNorm() < b.squaredNorm()) std::swap(a, b);  // b is better
    kernel.update(pair_event(a, b));
    linear.update(pair_event(a, b));
  }
  Eigen::MatrixXd test(200, 2);
  for (Eigen::Index r = 0; r < test.rows(); ++r) test.row(r) = draw().transpose();
  const CandidateSet set{"test", test, nullptr};
  const double kernel_agreement = pairwise_agreement(kernel.score(set), test);
  const double linear_agreement = pairwise_agreement(linear.score(set), test);
  EXPECT_GT(kernel_agreement, 0.85);
  EXPECT_LT(linear_agreement, 0.65);
}

TEST(KernelLearner, ExplanationAddsUpToTheScoreDifference) {
  std::vector<FeatureInfo> table(2);
  for (std::size_t i = 0; i < 2; ++i) {
    table[i].index = i;
    table[i].group = "arm";
    table[i].name = i == 0 ? "arm.a" : "arm.b";
    table[i].meaning = "a length";
    table[i].unit = "m";
  }
  KernelPreferenceLearner kernel({"arm", "arm"}, RandomFourierFeatures{});
  const Eigen::Vector2d a(0.5, -1.0), b(-0.25, 2.0);
  kernel.update(pair_event(b, a));
  const PreferenceExplanation why = explain_kernel_preference(kernel, a, b, a, b, table);
  Eigen::MatrixXd pair(2, 2);
  pair.row(0) = a.transpose();
  pair.row(1) = b.transpose();
  const Eigen::VectorXd scores = kernel.score(CandidateSet{"x", pair, nullptr});
  EXPECT_NEAR(why.score_a, scores[0], 1e-12);
  EXPECT_NEAR(why.score_b, scores[1], 1e-12);
  EXPECT_GT(why.score_a, why.score_b);
  double total = 0.0;
  bool kernel_part = false;
  for (const GroupContribution& g : why.groups) {
    total += g.contribution;
    kernel_part = kernel_part || g.group == "kernel";
  }
  EXPECT_NEAR(total, why.score_a - why.score_b, 1e-12);
  EXPECT_TRUE(kernel_part);
  ASSERT_TRUE(why.difference_deviation.has_value());
  EXPECT_GT(*why.difference_deviation, 0.0);
}

TEST(KernelLearner, SavesLoadsAndLearnsOnAndRefusesABadModel) {
  Eigen::MatrixXd rows(3, 2);
  rows << 1, 2, 3, 5, -1, 0.5;
  const FeatureScaling scaling = FeatureScaling::fit(rows, {"a", "b"});
  const Eigen::MatrixXd phi = scaling.apply_rows(rows);
  const CandidateSet set{"x", phi, nullptr};
  auto learner = make_learner("bayes-kernel", LearnerSettings{1.0, {"g", "h"}});
  learner->update(pair_event(phi.row(0).transpose(), phi.row(1).transpose()));
  const nlohmann::json saved = save_model(*learner, scaling);
  FeatureScaling loaded_scaling;
  auto loaded = load_model(JsonField(saved, "model.json"), {"a", "b"}, loaded_scaling);
  EXPECT_EQ(loaded->name(), "bayes-kernel");
  EXPECT_EQ(loaded->score(set), learner->score(set));
  const FeedbackEvent next = pair_event(phi.row(2).transpose(), phi.row(0).transpose());
  learner->update(next);
  loaded->update(next);
  EXPECT_EQ(loaded->score(set), learner->score(set));
  FeatureScaling unused;
  nlohmann::json bad = saved;
  bad["parameters"]["features"]["length_scale"] = -1.0;
  COACTIVE_EXPECT_INPUT_ERROR(load_model(JsonField(bad, "m.json"), {"a", "b"}, unused),
                              "m\\.json: parameters\\.features\\.length_scale: must be a positive number");
  bad = saved;
  bad["parameters"]["features"]["count"] = 3;  // the belief holds 2 + 512 weights
  COACTIVE_EXPECT_INPUT_ERROR(load_model(JsonField(bad, "m.json"), {"a", "b"}, unused),
                              "m\\.json: parameters\\.belief\\.w: expected one weight per feature");
}

}  // namespace
}  // namespace coactive
