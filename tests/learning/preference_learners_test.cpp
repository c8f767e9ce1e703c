#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "coactive/learning/factory.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/preference_learners.h"
#include "test_support.h"

namespace coactive {
namespace {

FeedbackEvent pair_event(const Eigen::VectorXd& top, const Eigen::VectorXd& feedback) {
  return {"task", top, feedback, "click-one-to-replace-top", nullptr};
}

TEST(AveragedPerceptron, RanksByTheAverageOfTheWeightsAfterEachUpdate) {
  AveragedPerceptron learner(2);
  Eigen::MatrixXd phi(2, 2);
  phi << 1.0, 0.0,  //
      0.0, 1.0;
  const CandidateSet set{"task", phi, nullptr};
  EXPECT_EQ(learner.score(set), Eigen::Vector2d(0, 0));
  // w_1 = (0, 1) - (1, 0) = (-1, 1); w_2 = w_1 + (1, 0) - (0, 1) = (0, 0); w_3 = w_2 + (-1, 1) = (-1, 1).
  learner.update(pair_event(phi.row(0).transpose(), phi.row(1).transpose()));
  EXPECT_EQ(learner.weights(), Eigen::Vector2d(-1, 1));
  learner.update(pair_event(phi.row(1).transpose(), phi.row(0).transpose()));
  EXPECT_EQ(learner.weights(), Eigen::Vector2d(-0.5, 0.5));  // (w_1 + w_2) / 2
  learner.update(pair_event(phi.row(0).transpose(), phi.row(1).transpose()));
  // (w_1 + w_2 + w_3) / 3 = (-2, 2) / 3, while the plain perceptron's last weights are (-1, 1).
  EXPECT_NEAR(learner.weights()[0], -2.0 / 3.0, 1e-15);
  EXPECT_NEAR(learner.weights()[1], 2.0 / 3.0, 1e-15);
  EXPECT_EQ(learner.updates(), 3u);
  EXPECT_EQ(learner.parameters()["last"], (std::vector<double>{-1.0, 1.0}));
}

TEST(BayesianLearner, FirstUpdateIsTheProbitMomentMatchByHand) {
  // Prior N(0, diag(1, 4)), noise beta = 1, one preference d = (1, 1).
  BayesianPreferenceOptions options;
  options.prior_variance = Eigen::Vector2d(1.0, 4.0);
  options.noise = 1.0;
  BayesianPreferenceLearner learner(options);
  learner.update(pair_event(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)));
  // Sigma d = (1, 4); d' Sigma d = 5; s = sqrt(1 + 5) = sqrt 6; m = 0, z = 0;
  // lambda = N(0) / Phi(0) = (1 / sqrt(2 pi)) / 0.5 = 2 / sqrt(2 pi).
  const double lambda = 2.0 / std::sqrt(2.0 * M_PI), s = std::sqrt(6.0);
  EXPECT_NEAR(learner.mean()[0], lambda / s * 1.0, 1e-14);
  EXPECT_NEAR(learner.mean()[1], lambda / s * 4.0, 1e-14);
  // Sigma' = Sigma - lambda^2 / s^2 (Sigma d)(Sigma d)'.
  const double k = lambda * lambda / 6.0;
  EXPECT_NEAR(learner.covariance()(0, 0), 1.0 - k * 1.0, 1e-14);
  EXPECT_NEAR(learner.covariance()(0, 1), -k * 4.0, 1e-14);
  EXPECT_NEAR(learner.covariance()(1, 1), 4.0 - k * 16.0, 1e-14);
  // The preferred candidate now scores higher, with a smaller uncertainty than a priori.
  Eigen::MatrixXd phi(2, 2);
  phi << 0, 0, 1, 1;
  const CandidateSet set{"task", phi, nullptr};
  EXPECT_GT(learner.score(set)[1], learner.score(set)[0]);
  EXPECT_NEAR(learner.score_deviation(set)[1], std::sqrt(5.0 - k * 25.0), 1e-12);
  EXPECT_EQ(learner.score_deviation(set)[0], 0.0);
}

TEST(BayesianLearner, AgreesWithNumericalMomentsOfTheTiltedPosterior) {
  // In one dimension the posterior p(w) ~ N(w; mu, v) Phi(w d / beta) can be integrated on a
  // grid; ADF's mean and variance are its exact first two moments.
  for (const double mu0 : {-2.0, 0.3, 3.0}) {
    BayesianPreferenceOptions options;
    options.prior_variance = Eigen::VectorXd::Constant(1, 0.7);
    options.noise = 0.5;
    BayesianPreferenceLearner learner(options);
    learner.set_belief(Eigen::VectorXd::Constant(1, mu0), Eigen::MatrixXd::Constant(1, 1, 0.7), 0);
    const double d = 1.3;
    learner.update(pair_event(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, d)));
    double z0 = 0, z1 = 0, z2 = 0;
    for (double w = mu0 - 12.0; w <= mu0 + 12.0; w += 1e-4) {
      const double density = std::exp(-0.5 * (w - mu0) * (w - mu0) / 0.7) * 0.5 * std::erfc(-(w * d / 0.5) / std::sqrt(2.0));
      z0 += density, z1 += density * w, z2 += density * w * w;
    }
    const double mean = z1 / z0, variance = z2 / z0 - mean * mean;
    EXPECT_NEAR(learner.mean()[0], mean, 1e-6) << mu0;
    EXPECT_NEAR(learner.covariance()(0, 0), variance, 1e-6) << mu0;
  }
}

TEST(BayesianLearner, AFarOutlierStillUpdatesFinitely) {
  // A preference against a confident belief (z about -60): lambda from its asymptote.
  BayesianPreferenceOptions options;
  options.prior_variance = Eigen::VectorXd::Constant(1, 1e-4);
  options.noise = 0.01;
  BayesianPreferenceLearner learner(options);
  learner.set_belief(Eigen::VectorXd::Constant(1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1e-4), 0);
  learner.update(pair_event(Eigen::VectorXd::Constant(1, 0.6), Eigen::VectorXd::Zero(1)));
  EXPECT_TRUE(learner.mean().allFinite());
  EXPECT_LT(learner.mean()[0], 1.0);
  EXPECT_GT(learner.covariance()(0, 0), 0.0);
}

TEST(BayesianLearner, BlockPriorSharesTheVarianceByGroup) {
  const std::vector<std::string> groups = {"oo", "oo", "oo", "arm"};
  const BayesianPreferenceOptions blocks = block_prior(groups);
  const BayesianPreferenceOptions flat = isotropic_prior(groups.size());
  // The same total prior variance, 4 / (2 * 4) = 0.5, split half and half between the groups.
  EXPECT_NEAR(blocks.prior_variance.sum(), flat.prior_variance.sum(), 1e-15);
  EXPECT_NEAR(blocks.prior_variance.head(3).sum(), 0.25, 1e-15);
  EXPECT_NEAR(blocks.prior_variance[3], 0.25, 1e-15);
  EXPECT_EQ(flat.prior_variance[0], 1.0 / 8.0);
}

TEST(BayesianLearner, InformationGainIsTheMutualInformationOfTheAnswer) {
  // One feature: candidate 1 differs from the reference (0) by d; w ~ N(mu, v). The mutual
  // information of the answer y ~ Bernoulli(Phi(w d / beta)) and w is H(E p) - E H(p), here by
  // quadrature over w.
  for (const double mu : {-1.0, 0.0, 0.4, 2.0})
    for (const double v : {0.05, 1.0, 6.0}) {
      BayesianPreferenceOptions options;
      options.prior_variance = Eigen::VectorXd::Constant(1, v);
      options.noise = 0.8;
      BayesianPreferenceLearner learner(options);
      learner.set_belief(Eigen::VectorXd::Constant(1, mu), Eigen::MatrixXd::Constant(1, 1, v), 0);
      Eigen::MatrixXd phi(2, 1);
      phi << 0.3, 1.5;  // d = 1.2
      const CandidateSet set{"x", phi, nullptr};
      const Eigen::VectorXd gain = learner.information_gain(set, 0);
      auto h = [](double p) { return p <= 0.0 || p >= 1.0 ? 0.0 : -p * std::log2(p) - (1.0 - p) * std::log2(1.0 - p); };
      double mass = 0.0, mean_p = 0.0, mean_h = 0.0;
      const double sd = std::sqrt(v);
      for (double w = mu - 10.0 * sd; w <= mu + 10.0 * sd; w += sd * 1e-4) {
        const double density = std::exp(-0.5 * (w - mu) * (w - mu) / v);
        const double p = 0.5 * std::erfc(-(w * 1.2 / 0.8) / std::sqrt(2.0));
        mass += density, mean_p += density * p, mean_h += density * h(p);
      }
      const double exact = h(mean_p / mass) - mean_h / mass;
      EXPECT_EQ(gain[0], 0.0);
      // Houlsby et al.'s closed form approximates Phi by a Gaussian for E H(p): within 1e-2 bits.
      EXPECT_NEAR(gain[1], exact, 1e-2) << mu << " " << v;
      EXPECT_GE(gain[1], 0.0);
    }
}

TEST(BayesianLearner, ActivePresentationKeepsTheBestFirstThenAsksWhatTellsMost) {
  BayesianPreferenceOptions options = isotropic_prior(2);
  options.active = true;
  BayesianPreferenceLearner learner(options);
  // Belief: w1 known to be about 1, w2 very uncertain.
  Eigen::Matrix2d covariance;
  covariance << 1e-4, 0.0, 0.0, 4.0;
  learner.set_belief(Eigen::Vector2d(1.0, 0.0), covariance, 0);
  Eigen::MatrixXd phi(4, 2);
  phi << 2.0, 0.0,   // best by mean
      1.5, 0.0,      // differs only along the known w1: nothing to learn
      1.0, 1.0,      // differs along the uncertain w2
      -3.0, 0.0;     // certainly worse
  const CandidateSet set{"x", phi, nullptr};
  const std::vector<std::size_t> shown = learner.presentation(set, 7);
  EXPECT_EQ(rank_by_score(learner.score(set), 7), (std::vector<std::size_t>{0, 1, 2, 3}));
  ASSERT_EQ(shown.size(), 4u);
  EXPECT_EQ(shown[0], 0u);
  EXPECT_EQ(shown[1], 2u);
  // Where w is known, the answer is the user's noise alone: nothing to learn from it.
  const Eigen::VectorXd gain = learner.information_gain(set, 0);
  EXPECT_GT(gain[2], 0.1);
  EXPECT_LT(gain[1], 1e-3);
  EXPECT_LT(gain[3], 1e-3);
  // Not active: the ranking by score.
  BayesianPreferenceLearner passive(isotropic_prior(2));
  passive.set_belief(Eigen::Vector2d(1.0, 0.0), covariance, 0);
  EXPECT_EQ(passive.presentation(set, 7), (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(Registry, MakesEveryLearnerByNameAndRefusesOthers) {
  LearnerSettings settings{1.0, {"a", "b", "c"}};
  for (const std::string& name : feedback_learner_names()) EXPECT_EQ(make_learner(name, settings)->name(), name);
  EXPECT_EQ(make_learner("manual", settings)->name(), "manual");
  COACTIVE_EXPECT_INPUT_ERROR(make_learner("perceptron", settings), "--learner: unknown learner 'perceptron'");
}

TEST(Model, AveragedAndBayesianLearnersSaveLoadAndLearnOn) {
  Eigen::MatrixXd rows(3, 2);
  rows << 1, 2, 3, 5, -1, 0.5;
  const FeatureScaling scaling = FeatureScaling::fit(rows, {"a", "b"});
  const Eigen::MatrixXd phi = scaling.apply_rows(rows);
  const CandidateSet set{"x", phi, nullptr, nullptr};
  const LearnerSettings settings{1.0, {"g", "h"}};
  for (const std::string name : {"tpp-averaged", "bayes", "bayes-blocks", "bayes-active"}) {
    auto learner = make_learner(name, settings);
    learner->update(pair_event(phi.row(0).transpose(), phi.row(1).transpose()));
    learner->update(pair_event(phi.row(1).transpose(), phi.row(2).transpose()));
    const nlohmann::json saved = save_model(*learner, scaling);
    FeatureScaling loaded_scaling;
    auto loaded = load_model(JsonField(saved, "model.json"), {"a", "b"}, loaded_scaling);
    EXPECT_EQ(loaded->name(), name);
    EXPECT_EQ(loaded->score(set), learner->score(set)) << name;
    // It learns on from where it was saved, exactly as the original.
    const FeedbackEvent next = pair_event(phi.row(2).transpose(), phi.row(0).transpose());
    learner->update(next);
    loaded->update(next);
    EXPECT_EQ(loaded->score(set), learner->score(set)) << name;
  }
  // A covariance of the wrong size is refused, naming the field.
  auto bayes = make_learner("bayes", settings);
  nlohmann::json saved = save_model(*bayes, scaling);
  saved["parameters"]["covariance"] = {1.0, 0.0};
  FeatureScaling unused;
  COACTIVE_EXPECT_INPUT_ERROR(load_model(JsonField(saved, "m.json"), {"a", "b"}, unused),
                              "m\\.json: parameters\\.covariance: expected the lower triangle");
}

TEST(Ndcg, ChanceLevelEqualsTheMeanOverEveryPermutation) {
  const std::vector<double> labels = {5, 1, 3, 3, 2};
  std::vector<std::size_t> order(labels.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (const std::size_t k : {std::size_t{1}, std::size_t{3}, std::size_t{7}}) {
    double sum = 0.0;
    std::size_t count = 0;
    std::vector<std::size_t> permutation = order;
    do {
      sum += ndcg_at_k(permutation, labels, k);
      ++count;
    } while (std::next_permutation(permutation.begin(), permutation.end()));
    EXPECT_NEAR(expected_random_ndcg(labels, k), sum / static_cast<double>(count), 1e-12) << k;
  }
  // nDCG@1 by hand: mean label 2.8 over the best label 5.
  EXPECT_NEAR(expected_random_ndcg(labels, 1), 2.8 / 5.0, 1e-15);
  EXPECT_EQ(expected_random_ndcg({0, 0}, 3), 0.0);
}

}  // namespace
}  // namespace coactive

namespace coactive {
namespace {

TEST(Explain, GroupsSumToTheScoreDifferenceAndNameTheirFeatures) {
  const AttributeVocabulary vocabulary = AttributeVocabulary::default_vocabulary();
  const std::vector<FeatureInfo> table = feature_table(vocabulary);
  const auto d = static_cast<Eigen::Index>(table.size());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(d), a = Eigen::VectorXd::Zero(d), b = Eigen::VectorXd::Zero(d);
  // Find a sharp-near-human pair feature and an arm feature by name.
  Eigen::Index human_sharp = -1, arm = -1, tilt = -1;
  for (const FeatureInfo& f : table) {
    if (f.name == "oo.human-sharp.below") human_sharp = static_cast<Eigen::Index>(f.index);
    if (f.name == "arm.p0.wrist_r_max") arm = static_cast<Eigen::Index>(f.index);
    if (f.name == "object.max_tilt") tilt = static_cast<Eigen::Index>(f.index);
  }
  ASSERT_GE(human_sharp, 0);
  ASSERT_GE(arm, 0);
  ASSERT_GE(tilt, 0);
  w[human_sharp] = -2.0, a[human_sharp] = 0.0, b[human_sharp] = 0.9;  // a is above a person less: +1.8 for a
  w[arm] = 0.5, a[arm] = 1.0, b[arm] = 2.0;                          // -0.5 for a
  w[tilt] = 1.0, a[tilt] = 0.3, b[tilt] = 0.1;                       // +0.2 for a
  const Eigen::MatrixXd covariance = Eigen::MatrixXd::Identity(d, d) * 0.25;
  const PreferenceExplanation why = explain_preference(w, a, b, a * 10.0, b * 10.0, table, &covariance);
  EXPECT_NEAR(why.score_a - why.score_b, 1.8 - 0.5 + 0.2, 1e-12);
  ASSERT_EQ(why.groups.size(), 3u);
  EXPECT_EQ(why.groups[0].group, "oo.human-sharp");
  EXPECT_NEAR(why.groups[0].contribution, 1.8, 1e-12);
  EXPECT_EQ(why.groups[1].group, "arm");
  EXPECT_EQ(why.groups[2].group, "object-orientation");
  EXPECT_EQ(why.groups[0].features[0].raw_b, 9.0);  // the raw values, as given
  double total = 0.0;
  for (const auto& g : why.groups) total += g.contribution;
  EXPECT_NEAR(total, why.score_a - why.score_b, 1e-12);
  // sd of (a - b) . w under N(., 0.25 I): 0.5 |a - b|.
  ASSERT_TRUE(why.difference_deviation);
  EXPECT_NEAR(*why.difference_deviation, 0.5 * (a - b).norm(), 1e-12);
  const std::vector<std::string> sentences = explanation_sentences(why, "A", "B", 2);
  ASSERT_EQ(sentences.size(), 2u);
  EXPECT_EQ(sentences[0].rfind("how the held 'sharp' object passes near and above 'human' objects: favours A by 1.80", 0), 0u)
      << sentences[0];
  EXPECT_NE(sentences[1].find("favours B by 0.50"), std::string::npos) << sentences[1];
}

}  // namespace
}  // namespace coactive
