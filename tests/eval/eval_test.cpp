#include "coactive/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include <gtest/gtest.h>

#include "coactive/eval/experiments.h"
#include "coactive/eval/feature_arrays.h"
#include "coactive/eval/linear_user.h"
#include "coactive/eval/rule_user.h"
#include "coactive/features/features.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/mmp.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/suites/expert_user.h"
#include "synthetic_suite.h"
#include "test_support.h"

namespace coactive {
namespace {

TEST(Feedback, EachModelOnAHandMadeRanking) {
  const std::vector<std::size_t> order = {0, 1, 2, 3, 4, 5};
  const std::vector<double> scores = {2, 1, 3, 5, 4, 1};
  Rng rng(1);
  // Scanning from the top, candidate 2 (score 3) is the first better than the top (score 2).
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneToReplaceTop, order, scores, rng), 2u);
  // The best of the top five is candidate 3 (score 5).
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneFromFive, order, scores, rng), 3u);
  // Five random candidates of six: the best drawn is 3 unless 3 was left out, then 4.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng r(seed);
    const auto choice = user_feedback(FeedbackModel::kApproximateArgmax, order, scores, r);
    ASSERT_TRUE(choice.has_value());
    EXPECT_TRUE(*choice == 3u || *choice == 4u) << *choice;
    Rng again(seed);
    EXPECT_EQ(user_feedback(FeedbackModel::kApproximateArgmax, order, scores, again), choice);
  }
  // When the top is already the best, no model gives feedback.
  const std::vector<std::size_t> best_first = {3, 0, 1, 2, 4, 5};
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneToReplaceTop, best_first, scores, rng));
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneFromFive, best_first, scores, rng));
  EXPECT_FALSE(user_feedback(FeedbackModel::kApproximateArgmax, best_first, scores, rng));
  // Ties go to the higher-ranked candidate.
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneFromFive, order, {1, 4, 4, 2, 2, 2}, rng), 1u);
  // With a margin, a candidate must beat the top (2) by more than it: 3 is not enough at 1.5,
  // 5 (candidate 3) is; at 3 nothing is, not even the best.
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneToReplaceTop, order, scores, rng, 1.5), 3u);
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneFromFive, order, scores, rng, 1.5), 3u);
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneToReplaceTop, order, scores, rng, 3.0));
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneFromFive, order, scores, rng, 3.0));
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng r(seed);
    EXPECT_FALSE(user_feedback(FeedbackModel::kApproximateArgmax, order, scores, r, 3.0));
    // At 2.5 only candidate 3 (5) is enough, not 4 (4): feedback exactly when 3 is drawn,
    // the same draws as without a margin.
    Rng with(seed), without(seed);
    const auto drawn = user_feedback(FeedbackModel::kApproximateArgmax, order, scores, without);
    const auto choice = user_feedback(FeedbackModel::kApproximateArgmax, order, scores, with, 2.5);
    EXPECT_EQ(choice, drawn == 3u ? std::optional<std::size_t>(3u) : std::nullopt) << seed;
  }
  COACTIVE_EXPECT_INPUT_ERROR(parse_feedback_model("shout"), "--feedback: unknown feedback model 'shout'");
}

// A task's test scenarios, in order.
std::vector<const Scenario*> test_scenarios(const Task& task) {
  std::vector<const Scenario*> tests;
  for (const Scenario& s : task.scenarios)
    if (s.role == "test") tests.push_back(&s);
  return tests;
}

// The protocol's scaling, by hand: one standardisation fitted on every training candidate.
FeatureScaling training_scaling(const Dataset& dataset, std::vector<std::string>& names) {
  for (const auto& f : feature_table(dataset.vocabulary)) names.push_back(f.name);
  Eigen::MatrixXd fitting(0, static_cast<Eigen::Index>(names.size()));
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios)
      if (s.role == "train") {
        fitting.conservativeResize(fitting.rows() + s.raw_features.rows(), Eigen::NoChange);
        fitting.bottomRows(s.raw_features.rows()) = s.raw_features;
      }
  return FeatureScaling::fit(fitting, names);
}

class SyntheticSuite : public ::testing::Test {
 protected:
  void SetUp() override { testing::write_synthetic_suite(dir); }
  testing::TempDir dir;
};

TEST_F(SyntheticSuite, RunsEndToEndDeterministically) {
  Dataset dataset = read_dataset(dir.path());
  ASSERT_EQ(dataset.tasks.size(), 2u);
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 12;
  const EvalResult a = run_evaluation(dataset, options);
  const EvalResult b = run_evaluation(dataset, options);
  ASSERT_EQ(a.ndcg1.size(), 12u);
  ASSERT_EQ(a.ndcg3.size(), 12u);
  ASSERT_EQ(a.regret.size(), 12u);
  EXPECT_EQ(a.ndcg3, b.ndcg3);
  EXPECT_EQ(a.regret, b.regret);
  for (double v : a.ndcg3) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_EQ(a.by_category.size(), 2u);
  EXPECT_GT(a.feedbacks, 0u);
  // Tasks run in parallel; one thread gives the same numbers.
  options.threads = 1;
  const EvalResult one_thread = run_evaluation(dataset, options);
  EXPECT_EQ(one_thread.ndcg1, a.ndcg1);
  EXPECT_EQ(one_thread.ndcg3, a.ndcg3);
  EXPECT_EQ(one_thread.regret, a.regret);
  EXPECT_EQ(one_thread.by_split.at("same").ndcg3, a.by_split.at("same").ndcg3);
  options.threads = 0;
  options.setting = "pretrained";
  const EvalResult pre = run_evaluation(dataset, options);
  EXPECT_EQ(pre.ndcg3.size(), 12u);
  options.learner = "geometric";
  const EvalResult geometric = run_evaluation(dataset, options);
  // The Geometric ranking never learns: its nDCG is the same at every iteration.
  EXPECT_EQ(geometric.ndcg3.front(), geometric.ndcg3.back());
}

TEST_F(SyntheticSuite, OnlineProtocolRecomputedByHand) {
  // A second test scenario for task 0 (the training scene again, as another object, so its
  // split is new-object): tasks then differ in their number of test scenarios.
  auto suite = nlohmann::json::parse(testing::read_text(dir.path() / "suite.json"));
  nlohmann::json extra = suite["tasks"][0]["scenarios"][0];
  extra["id"] = "t0s2";
  extra["role"] = "test";
  extra["object"] = "glass";
  suite["tasks"][0]["scenarios"].push_back(extra);
  dir.write("suite.json", suite.dump());
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  ASSERT_EQ(dataset.tasks[0].scenarios[2].split, "new-object");
  EvalOptions options;
  options.iterations = 3;
  options.feedback = FeedbackModel::kClickOneFromFive;
  // The protocol of docs/protocol.md, by hand: one scaling fitted on the training candidates;
  // on every test scenario a TPP (w = 0, or the pre-training loop's w, which train_learner
  // computes with the same rounds) ranks (presentation seed), takes the best of its top five
  // as feedback and is measured on the same scenario (measurement seed); means per task over
  // its test scenarios, then over tasks.
  std::vector<std::string> names;
  const FeatureScaling scaling = training_scaling(dataset, names);
  for (const std::string setting : {"untrained", "pretrained"}) {
    options.setting = setting;
    const EvalResult r = run_evaluation(dataset, options);
    TrajectoryPreferencePerceptron start(names.size());
    if (setting == "pretrained") {
      FeatureScaling fitted;
      const auto trained = train_learner(dataset, options, fitted);
      ASSERT_EQ(trained->name(), "tpp");
      start.set_weights(dynamic_cast<const TrajectoryPreferencePerceptron&>(*trained).weights());
    }
    std::vector<double> ndcg1(3, 0.0), ndcg3(3, 0.0), new_object(3, 0.0);
    std::size_t feedbacks = 0;
    // For the regret reference: alpha over the feedbacks, and per sequence the gaps and gains
    // of the theorem's slack.
    double alpha_sum = 0.0;
    std::size_t alpha_samples = 0;
    std::vector<std::tuple<double, std::vector<double>, std::vector<double>>> sequences;  // weight, gaps, gains
    for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
      const std::vector<const Scenario*> tests = test_scenarios(dataset.tasks[t]);
      const double weight = 1.0 / static_cast<double>(tests.size() * dataset.tasks.size());
      for (std::size_t j = 0; j < tests.size(); ++j) {
        const Scenario& s = *tests[j];
        ASSERT_GE(s.trajectories.size(), 5u);
        const CandidateSet set{"", scaling.apply_rows(s.raw_features), &s.trajectories, &s.scene, s.world.get()};
        const std::uint64_t episode = derive_seed(derive_seed(options.seed, t), j);
        TrajectoryPreferencePerceptron tpp = start;
        auto& [sequence_weight, gaps, gains] = sequences.emplace_back(weight, std::vector<double>{}, std::vector<double>{});
        (void)sequence_weight;
        const double top_label = *std::max_element(s.labels.begin(), s.labels.end());
        for (std::size_t i = 0; i < 3; ++i) {
          const auto presented = rank_by_score(tpp.score(set), derive_seed(episode ^ 0x5eedULL, i));
          std::size_t best = presented[0];
          for (std::size_t k = 1; k < 5; ++k)
            if (s.labels[presented[k]] > s.labels[best]) best = presented[k];
          const double u_t = s.labels[presented[0]];
          gaps.push_back(top_label - u_t);
          gains.push_back(s.labels[best] - u_t);
          if (best != presented[0] && top_label > u_t) {
            alpha_sum += (s.labels[best] - u_t) / (top_label - u_t);
            ++alpha_samples;
          }
          if (best != presented[0]) {
            tpp.update({"", set.phi.row(static_cast<Eigen::Index>(presented[0])).transpose(),
                        set.phi.row(static_cast<Eigen::Index>(best)).transpose(), "click-one-from-5", nullptr});
            ++feedbacks;
          }
          const auto measured = rank_by_score(tpp.score(set), derive_seed(episode, i));
          ndcg1[i] += ndcg_at_k(measured, s.labels, 1) * weight;
          ndcg3[i] += ndcg_at_k(measured, s.labels, 3) * weight;
          if (s.split == "new-object") new_object[i] = ndcg_at_k(measured, s.labels, 3);
        }
      }
    }
    EXPECT_EQ(r.feedbacks, feedbacks) << setting;
    ASSERT_TRUE(r.regret_reference);
    const RegretReference& ref = *r.regret_reference;
    EXPECT_EQ(ref.alpha_samples, alpha_samples);
    if (setting == "untrained") {
      EXPECT_GT(alpha_samples, 0u) << "the slack is checked on the untrained runs";
    }
    if (alpha_samples == 0) {  // pre-trained well enough: no feedback, no alpha, no reference
      EXPECT_TRUE(ref.curve.empty() && ref.slack.empty() && ref.bound.empty()) << setting;
    } else {
      const double alpha = alpha_sum / static_cast<double>(alpha_samples);
      EXPECT_NEAR(ref.alpha, alpha, 1e-12) << setting;
      std::vector<double> slack(3, 0.0);
      for (const auto& [w, gaps, gains] : sequences) {
        double sum = 0.0;
        for (std::size_t i = 0; i < 3; ++i) {
          sum += std::max(0.0, alpha * gaps[i] - gains[i]);
          slack[i] += w * sum / static_cast<double>(i + 1);
        }
      }
      ASSERT_EQ(ref.slack.size(), 3u) << setting;
      ASSERT_EQ(ref.bound.size(), 3u) << setting;
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(ref.slack[i], slack[i], 1e-12) << setting << " " << i;
        EXPECT_NEAR(ref.bound[i], ref.curve[i] + slack[i] / alpha, 1e-9) << setting << " " << i;
      }
    }
    ASSERT_EQ(r.by_split.at("new-object").tasks, 1u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(r.ndcg1[i], ndcg1[i], 1e-12) << setting << " " << i;
      EXPECT_NEAR(r.ndcg3[i], ndcg3[i], 1e-12) << setting << " " << i;
      EXPECT_NEAR(r.by_split.at("new-object").ndcg3[i], new_object[i], 1e-12) << setting << " " << i;
    }
    // Leaving the other splits out gives that scenario the same episode and the same curve.
    EvalOptions only = options;
    only.test_split = "new-object";
    const EvalResult filtered = run_evaluation(dataset, only);
    EXPECT_EQ(filtered.tasks, 1u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(filtered.ndcg3[i], new_object[i], 1e-12) << setting << " " << i;
  }
  // The held-out protocol measures other scenarios than it learns on: other numbers.
  options.setting = "untrained";
  const EvalResult online = run_evaluation(dataset, options);
  options.protocol = "held-out";
  const EvalResult held_out = run_evaluation(dataset, options);
  EXPECT_EQ(held_out.ndcg3.size(), 3u);
  EXPECT_NE(held_out.ndcg3, online.ndcg3);
  options.protocol = "offline";
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--protocol: expected online, held-out or fresh-pool, got 'offline'");
}

TEST_F(SyntheticSuite, NoisyFeedbackRecomputedByHand) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 4;
  options.feedback_noise = 0.75;
  const EvalResult r = run_evaluation(dataset, options);
  // By hand (docs/protocol.md, *Noisy feedback*): in every round the user perceives the labels
  // plus fresh normal noise (its own generator, seeded from the round's presentation seed),
  // clicks the first candidate that looks better than the top, and nDCG and alpha use the
  // labels themselves.
  std::vector<std::string> names;
  const FeatureScaling scaling = training_scaling(dataset, names);
  std::vector<double> ndcg1(4, 0.0), ndcg3(4, 0.0);
  std::size_t feedbacks = 0, worse = 0, alpha_samples = 0;
  double alpha_sum = 0.0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    const std::vector<const Scenario*> tests = test_scenarios(dataset.tasks[t]);
    const double weight = 1.0 / static_cast<double>(tests.size() * dataset.tasks.size());
    for (std::size_t j = 0; j < tests.size(); ++j) {
      const Scenario& s = *tests[j];
      const CandidateSet set{"", scaling.apply_rows(s.raw_features), &s.trajectories, &s.scene, s.world.get()};
      const std::uint64_t episode = derive_seed(derive_seed(options.seed, t), j);
      const double best_label = *std::max_element(s.labels.begin(), s.labels.end());
      TrajectoryPreferencePerceptron tpp(names.size());
      for (std::size_t i = 0; i < 4; ++i) {
        const std::uint64_t round_seed = derive_seed(episode ^ 0x5eedULL, i);
        const auto presented = rank_by_score(tpp.score(set), round_seed);
        Rng noise(derive_seed(round_seed, 0x401eULL));
        std::vector<double> seen = s.labels;
        for (double& u : seen) u += 0.75 * standard_normal(noise);
        std::optional<std::size_t> click;
        for (std::size_t k = 1; k < presented.size() && !click; ++k)
          if (seen[presented[k]] > seen[presented[0]]) click = presented[k];
        if (click) {
          const double u_t = s.labels[presented[0]], u_bar = s.labels[*click];
          if (u_bar < u_t) ++worse;
          if (best_label > u_t) {
            alpha_sum += (u_bar - u_t) / (std::max(best_label, u_bar) - u_t);
            ++alpha_samples;
          }
          tpp.update({"", set.phi.row(static_cast<Eigen::Index>(presented[0])).transpose(),
                      set.phi.row(static_cast<Eigen::Index>(*click)).transpose(), "click-one-to-replace-top", nullptr});
          ++feedbacks;
        }
        const auto measured = rank_by_score(tpp.score(set), derive_seed(episode, i));
        ndcg1[i] += ndcg_at_k(measured, s.labels, 1) * weight;
        ndcg3[i] += ndcg_at_k(measured, s.labels, 3) * weight;
      }
    }
  }
  EXPECT_EQ(r.feedbacks, feedbacks);
  // The noise matters: some feedback is worse than the top by the labels, which the
  // noiseless user never gives.
  EXPECT_GT(worse, 0u);
  ASSERT_TRUE(r.regret_reference);
  EXPECT_EQ(r.regret_reference->alpha_samples, alpha_samples);
  EXPECT_NEAR(r.regret_reference->alpha, alpha_sum / static_cast<double>(alpha_samples), 1e-12);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.ndcg1[i], ndcg1[i], 1e-12) << i;
    EXPECT_NEAR(r.ndcg3[i], ndcg3[i], 1e-12) << i;
  }
  // The noiseless user, who never clicks a candidate labelled as the top or below, gives fewer.
  EvalOptions noiseless = options;
  noiseless.feedback_noise = 0.0;
  EXPECT_LT(run_evaluation(dataset, noiseless).feedbacks, r.feedbacks);
  // The same numbers on one thread as on four, and for MMP-online too.
  options.threads = 1;
  EXPECT_EQ(run_evaluation(dataset, options).ndcg3, r.ndcg3);
  options.threads = 4;
  EXPECT_EQ(run_evaluation(dataset, options).ndcg3, r.ndcg3);
  options.learner = "mmp-online";
  options.mmp_c_grid = {1.0};
  const EvalResult mmp_four = run_evaluation(dataset, options);
  options.threads = 1;
  EXPECT_EQ(run_evaluation(dataset, options).ndcg3, mmp_four.ndcg3);
  // A margin below the labels' step of 1 changes nothing without noise; a margin of 1 ignores
  // one-step improvements, so the user gives less feedback.
  EvalOptions margin = noiseless;
  margin.feedback_margin = 0.5;
  const EvalResult half = run_evaluation(dataset, margin);
  const EvalResult none = run_evaluation(dataset, noiseless);
  EXPECT_EQ(half.ndcg3, none.ndcg3);
  EXPECT_EQ(half.feedbacks, none.feedbacks);
  margin.feedback_margin = 1.0;
  EXPECT_LT(run_evaluation(dataset, margin).feedbacks, none.feedbacks);
  margin.feedback_margin = -1.0;
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, margin), "--feedback-margin: must be a finite number >= 0");
  options.feedback_noise = -0.1;
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--feedback-noise: must be a finite number >= 0");
  options.feedback_noise = std::nan("");
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--feedback-noise: must be a finite number >= 0");
}

// Judges a scenario's own candidates by their labels and every trajectory planned during the
// experiment as 5, the best label.
class CorrectionsAreBestUser : public UserModel {
 public:
  std::string name() const override { return "corrections-are-best"; }
  bool scores_new_trajectories() const override { return true; }
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override {
    std::vector<double> out;
    for (const Trajectory& t : trajectories) {
      double u = 5.0;
      for (std::size_t i = 0; i < scenario.trajectories.size(); ++i)
        if (scenario.trajectories[i].id == t.id) u = scenario.labels[i];
      out.push_back(u);
    }
    return out;
  }
};

TEST_F(SyntheticSuite, NoisyCorrectionsAreScoredByTheJudgement) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  CorrectionsAreBestUser user;
  EvalOptions options;
  options.iterations = 3;
  options.user = &user;
  options.feedback = FeedbackModel::kWaypointCorrection;
  options.feedback_noise = 0.75;
  const EvalResult r = run_evaluation(dataset, options);
  // The user sees its corrections as 5 plus noise and sometimes drops one as no better than
  // the top; a correction given is judged 5, the best label, so every alpha is exactly 1.
  // (Were the perceived score used, alpha would differ from 1 whenever the noise is negative.)
  ASSERT_TRUE(r.regret_reference);
  ASSERT_GT(r.regret_reference->alpha_samples, 0u);
  EXPECT_DOUBLE_EQ(r.regret_reference->alpha, 1.0);
  EXPECT_EQ(r.corrections_failed, 0u);
  // Without noise every round whose top is not the best gives a correction; the noise drops
  // some.
  EvalOptions noiseless = options;
  noiseless.feedback_noise = 0.0;
  const EvalResult plain = run_evaluation(dataset, noiseless);
  EXPECT_DOUBLE_EQ(plain.regret_reference->alpha, 1.0);
  EXPECT_NE(plain.feedbacks, r.feedbacks);
}

TEST(Learners, CloneLearnsOnIndependently) {
  TrajectoryPreferencePerceptron tpp(2);
  tpp.update({"", Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 0), "click-one-to-replace-top", nullptr});
  const std::unique_ptr<Learner> copy = tpp.clone();
  copy->update({"", Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 3), "click-one-to-replace-top", nullptr});
  EXPECT_EQ(tpp.weights(), Eigen::Vector2d(1, -1));
  EXPECT_EQ(dynamic_cast<const TrajectoryPreferencePerceptron&>(*copy).weights(), Eigen::Vector2d(1, 2));
  MaxMarginPlanning mmp(2, 1.0);
  mmp.update({"", Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 0), "click-one-to-replace-top", nullptr});
  const std::unique_ptr<Learner> mmp_copy = mmp.clone();
  EXPECT_EQ(dynamic_cast<const MaxMarginPlanning&>(*mmp_copy).weights(), mmp.weights());
  EXPECT_EQ(dynamic_cast<const MaxMarginPlanning&>(*mmp_copy).samples(), 1u);
}

TEST_F(SyntheticSuite, MmpOnlinePicksItsCInHindsight) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.learner = "mmp-online";
  options.iterations = 6;
  options.mmp_c_grid = {0.1, 10.0};
  const EvalResult a = run_evaluation(dataset, options);
  ASSERT_TRUE(a.hindsight);
  EXPECT_EQ(a.hindsight->grid, options.mmp_c_grid);
  ASSERT_EQ(a.hindsight->mean_ndcg3.size(), 2u);
  // The picked C is the one with the best mean nDCG@3, and the result is that run's.
  const std::size_t best = a.hindsight->mean_ndcg3[1] > a.hindsight->mean_ndcg3[0] ? 1 : 0;
  EXPECT_EQ(a.hindsight->picked, options.mmp_c_grid[best]);
  EXPECT_EQ(a.mean_ndcg3, a.hindsight->mean_ndcg3[best]);
  EXPECT_GT(a.feedbacks, 0u);
  // Deterministic whatever the thread count.
  options.threads = 1;
  const EvalResult b = run_evaluation(dataset, options);
  EXPECT_EQ(a.ndcg3, b.ndcg3);
  EXPECT_EQ(a.hindsight->mean_ndcg1, b.hindsight->mean_ndcg1);
  options.setting = "pretrained";
  const EvalResult pre = run_evaluation(dataset, options);
  EXPECT_EQ(pre.ndcg1.size(), 6u);
  options.mmp_c_grid = {};
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--mmp-c: the grid of C values is empty");
}

TEST_F(SyntheticSuite, SeedsAreAveragedWithTheirSpread) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 5;
  options.feedback = FeedbackModel::kApproximateArgmax;
  options.seeds = 3;
  const EvalResult all = run_evaluation(dataset, options);
  ASSERT_EQ(all.per_seed.size(), 3u);
  double mean = 0.0;
  std::vector<std::vector<double>> curves;
  for (std::uint64_t s = 0; s < 3; ++s) {
    EvalOptions one = options;
    one.seeds = 1;
    one.seed = options.seed + s;
    const EvalResult r = run_evaluation(dataset, one);
    EXPECT_EQ(all.per_seed[s].first, one.seed);
    EXPECT_DOUBLE_EQ(all.per_seed[s].second.second, r.mean_ndcg3);
    mean += r.mean_ndcg3 / 3.0;
    curves.push_back(r.ndcg1);
  }
  EXPECT_NEAR(all.mean_ndcg3, mean, 1e-12);
  // Sample standard deviation of the three runs at the first iteration.
  const double m = (curves[0][0] + curves[1][0] + curves[2][0]) / 3.0;
  double var = 0.0;
  for (const auto& c : curves) var += (c[0] - m) * (c[0] - m) / 2.0;
  EXPECT_NEAR(all.ndcg1_std[0], std::sqrt(var), 1e-12);
  // The regret reference: alpha of re-rank feedback is in (0, 1], the curve falls as 1/sqrt(t).
  ASSERT_TRUE(all.regret_reference);
  const RegretReference& ref = *all.regret_reference;
  EXPECT_GT(ref.alpha_samples, 0u);
  EXPECT_GT(ref.alpha, 0.0);
  EXPECT_LE(ref.alpha, 1.0);
  EXPECT_GT(ref.feature_bound, 0.0);
  ASSERT_EQ(ref.curve.size(), 5u);
  EXPECT_NEAR(ref.curve[3], ref.curve[0] / 2.0, 1e-12);
  EXPECT_NEAR(ref.curve[0], 2.0 * ref.feature_bound * ref.w_star_norm / ref.alpha, 1e-9);
}

TEST(WaypointCorrectionUser, TheLabelsMoveTheNextWaypointWhenOneCannotBePlanned) {
  Scenario scenario;
  scenario.scene = default_scene();
  auto robot = std::make_shared<RobotModel>(RobotModel::load(scenario.scene.robot, scenario.scene.source));
  scenario.robot = robot;
  scenario.world = std::make_shared<CollisionWorld>(scenario.scene, *robot);
  SamplerOptions sampling;
  sampling.count = 16;
  sampling.seed = 3;
  const SampleReport report =
      sample_trajectories(*scenario.world, start_configuration(scenario.scene, *robot), sampling);
  ASSERT_EQ(report.status, SampleStatus::kComplete) << report.message;
  scenario.trajectories = report.trajectories;
  const std::size_t n = scenario.trajectories.size();
  // A robot that can only join straight segments: its RRTConnect gets a single check.
  SamplerOptions planner;
  planner.seed = 5;
  planner.max_checks_per_attempt = 1;
  std::size_t fell_back = 0, none_planned = 0;
  for (std::size_t top = 0; top < n; ++top)
    for (std::size_t best = 0; best < n; ++best) {
      if (best == top) continue;
      std::vector<double> labels(n, 1.0);
      labels[best] = 5.0;
      std::vector<std::size_t> order = {top};
      for (std::size_t i = 0; i < n; ++i)
        if (i != top) order.push_back(i);
      // The three most offending waypoints of the top (protocol.md), and whether each can be
      // planned on its own.
      const Trajectory& a = scenario.trajectories[top];
      const Trajectory& b = scenario.trajectories[best];
      ASSERT_EQ(a.waypoints.size(), b.waypoints.size());  // partners share the index
      std::vector<std::pair<double, std::size_t>> offence;
      for (std::size_t i = 1; i + 1 < a.waypoints.size(); ++i)
        offence.emplace_back((a.waypoints[i].object.translation() - b.waypoints[i].object.translation()).norm(), i);
      std::stable_sort(offence.begin(), offence.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      ASSERT_GE(offence.size(), 3u);
      std::vector<bool> planned;
      for (std::size_t k = 0; k < 3; ++k) {
        SamplerOptions options = planner;
        options.seed = derive_seed(planner.seed, offence[k].second);
        planned.push_back(replan_through_waypoint(*scenario.world, a, offence[k].second,
                                                  b.waypoints[offence[k].second].q, options)
                              .status == CorrectionStatus::kPlanned);
      }
      const WaypointCorrection correction = simulate_waypoint_correction(scenario, order, labels, {}, planner);
      const auto first = std::find(planned.begin(), planned.end(), true);
      if (first == planned.end()) {
        EXPECT_FALSE(correction.trajectory);
        EXPECT_TRUE(correction.replan_failed);
        ++none_planned;
        continue;
      }
      ASSERT_TRUE(correction.trajectory) << top << " " << best;
      EXPECT_FALSE(correction.replan_failed);
      const auto k = static_cast<std::size_t>(first - planned.begin());
      EXPECT_EQ(correction.trajectory->diversity.at("waypoint").get<std::size_t>(), offence[k].second);
      if (k > 0) ++fell_back;
    }
  // Both cases occur among these pairs (so the checks above are not empty).
  EXPECT_GE(fell_back, 1u) << none_planned << " pairs with no try planned";
  EXPECT_GE(none_planned, 1u) << fell_back << " pairs where the labels fell back";
}

TEST_F(SyntheticSuite, WaypointCorrectionFeedback) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  const Scenario& scenario = dataset.tasks[0].scenarios[0];
  // The ranking puts the worst-labelled candidate first.
  std::vector<std::size_t> order(scenario.trajectories.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scenario.labels[a] < scenario.labels[b]; });
  SamplerOptions planner;
  planner.seed = 5;
  const WaypointCorrection labels_user = simulate_waypoint_correction(scenario, order, scenario.labels, {}, planner);
  ASSERT_TRUE(labels_user.trajectory);
  EXPECT_FALSE(labels_user.score);
  const Trajectory& top = scenario.trajectories[order.front()];
  const Trajectory& corrected = *labels_user.trajectory;
  EXPECT_EQ(corrected.diversity.at("corrected_from"), top.id);
  const auto index = corrected.diversity.at("waypoint").get<std::size_t>();
  // The moved waypoint is where the top and the best candidate differ most, and it now lies
  // on the best candidate's configuration.
  std::size_t best = order.front();
  for (std::size_t i : order)
    if (scenario.labels[i] > scenario.labels[best]) best = i;
  double farthest = 0.0;
  std::size_t expected = 0;
  for (std::size_t i = 1; i + 1 < top.waypoints.size(); ++i) {
    const double d = (top.waypoints[i].object.translation() - scenario.trajectories[best].waypoints[i].object.translation()).norm();
    if (d > farthest) farthest = d, expected = i;
  }
  EXPECT_EQ(index, expected);
  const auto via_index = corrected.diversity.at("via_index").get<std::size_t>();
  EXPECT_LT((corrected.waypoints[via_index].q - scenario.trajectories[best].waypoints[index].q).norm(), 1e-12);
  EXPECT_TRUE(trajectory_is_valid(*scenario.world, corrected, SegmentResolution{}));
  // A scoring user keeps the correction it scores best, and none that does not beat the top.
  std::size_t calls = 0;
  const auto liked = simulate_waypoint_correction(scenario, order, scenario.labels,
                                                  [&](const Trajectory&) { return 1.0 + static_cast<double>(++calls); }, planner);
  ASSERT_TRUE(liked.trajectory);
  EXPECT_EQ(calls, 3u);
  EXPECT_EQ(*liked.score, 4.0);  // the third try scored 4
  const auto disliked = simulate_waypoint_correction(scenario, order, scenario.labels,
                                                     [](const Trajectory&) { return 1.0; }, planner);
  EXPECT_FALSE(disliked.trajectory);
  EXPECT_FALSE(disliked.replan_failed);
  // With a margin (top labelled 1, best 5): the labels correct only when 5 beats 1 by more
  // than it; the scoring user keeps its best try (4) only when that beats 1 by more than it.
  ASSERT_EQ(scenario.labels[order.front()], 1.0);
  ASSERT_EQ(scenario.labels[best], 5.0);
  EXPECT_TRUE(simulate_waypoint_correction(scenario, order, scenario.labels, {}, planner, 3, 3.5).trajectory);
  EXPECT_FALSE(simulate_waypoint_correction(scenario, order, scenario.labels, {}, planner, 3, 4.0).trajectory);
  for (const auto& [margin, kept] : {std::pair{2.5, true}, std::pair{3.0, false}}) {
    calls = 0;
    const auto within = simulate_waypoint_correction(
        scenario, order, scenario.labels, [&](const Trajectory&) { return 1.0 + static_cast<double>(++calls); }, planner, 3,
        margin);
    EXPECT_EQ(within.trajectory.has_value(), kept) << margin;
    EXPECT_EQ(calls, 3u) << margin;
  }
  // No correction when the top is already the best.
  std::vector<std::size_t> best_first = order;
  std::reverse(best_first.begin(), best_first.end());
  EXPECT_FALSE(simulate_waypoint_correction(scenario, best_first, scenario.labels, {}, planner).trajectory);

  // The loop runs with waypoint corrections, and with the mixed user.
  EvalOptions options;
  options.iterations = 4;
  options.feedback = FeedbackModel::kWaypointCorrection;
  const EvalResult a = run_evaluation(dataset, options);
  EXPECT_GT(a.feedbacks, 0u);
  EXPECT_EQ(a.ndcg3, run_evaluation(dataset, options).ndcg3);
  options.feedback = FeedbackModel::kMixed;
  EXPECT_GT(run_evaluation(dataset, options).feedbacks, 0u);
}

TEST_F(SyntheticSuite, ExternalUserProgram) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  const std::string program = COACTIVE_TEST_USER_PATH;
  {
    ExternalUser user(program + " height");
    const Scenario& scenario = dataset.tasks[0].scenarios[0];
    const std::vector<double> scores = user.score(scenario, scenario.trajectories);
    ASSERT_EQ(scores.size(), scenario.trajectories.size());
    for (std::size_t i = 0; i < scores.size(); ++i) {
      double top = -1e9;
      for (const auto& w : scenario.trajectories[i].waypoints) top = std::max(top, w.object.translation().z());
      EXPECT_NEAR(scores[i], std::clamp(5.0 - 4.0 * (top - 0.85) / 0.4, 1.0, 5.0), 1e-9);
    }
    EXPECT_EQ(user.requests(), 1u);
  }
  {
    ExternalUser user(program + " height");
    EvalOptions options;
    options.iterations = 4;
    options.user = &user;
    options.feedback = FeedbackModel::kWaypointCorrection;
    const EvalResult r = run_evaluation(dataset, options);
    EXPECT_GT(r.feedbacks, 0u);
    // One request per scenario for its candidates, then one per tried correction.
    EXPECT_GT(user.requests(), 4u);
    ASSERT_TRUE(r.regret_reference);
    EXPECT_GT(r.regret_reference->alpha_samples, 0u);
  }
  const Scenario& scenario = dataset.tasks[0].scenarios[0];
  ExternalUser short_answer(program + " wrong-count");
  COACTIVE_EXPECT_INPUT_ERROR(short_answer.score(scenario, scenario.trajectories),
                              "user program .*: request 1\\.scores: expected 10 scores, got 9");
  ExternalUser quits(program + " exit");
  COACTIVE_EXPECT_INPUT_ERROR(quits.score(scenario, scenario.trajectories),
                              "request 1: the program ended without answering");
  ExternalUser garbage(program + " not-json");
  COACTIVE_EXPECT_INPUT_ERROR(garbage.score(scenario, scenario.trajectories), "request 1: the answer is not valid JSON");
  // A request of several MB, larger than the socket's buffers: a program that echoes it back
  // while it reads (cat) must not deadlock the exchange, and one that reads nothing must meet
  // the timeout instead of blocking the sender forever.
  std::vector<Trajectory> many;
  for (int copy = 0; copy < 40; ++copy) many.insert(many.end(), scenario.trajectories.begin(), scenario.trajectories.end());
  ExternalUser echo("cat", 30.0);
  COACTIVE_EXPECT_INPUT_ERROR(echo.score(scenario, many), "user program 'cat': request 1\\.[a-z]+: unknown field");
  ExternalUser deaf("sleep 30", 0.5);
  COACTIVE_EXPECT_INPUT_ERROR(deaf.score(scenario, many), "request 1: the program did not read its request within 0\\.5 s");
  ExternalUser missing("/nonexistent/user-program");
  COACTIVE_EXPECT_INPUT_ERROR(missing.score(scenario, scenario.trajectories),
                              "ended without answering|stopped reading its input");
  LabelUser labels;
  COACTIVE_EXPECT_INPUT_ERROR(labels.score(scenario, {Trajectory{}}), "user: the dataset's labels cannot score");
}

TEST_F(SyntheticSuite, SimulatedExpertAsTheUser) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  const Scenario& scenario = dataset.tasks[0].scenarios[0];
  ExpertUser user("expert", builtin_user("expert"));
  const SimulatedExpert expert(builtin_user("expert"));
  // The scenario's own set is scored as a set.
  EXPECT_EQ(user.score(scenario, scenario.trajectories), expert.scores(scenario.scene, *scenario.world, scenario.trajectories));
  // A new trajectory: its detour against the set's shortest candidate.
  Trajectory fresh = scenario.trajectories[3];
  fresh.id = "new";
  std::size_t shortest = 0;
  for (std::size_t i = 1; i < scenario.trajectories.size(); ++i)
    if (scenario.trajectories[i].object_length < scenario.trajectories[shortest].object_length) shortest = i;
  const auto pair = expert.assess_candidates(scenario.scene, *scenario.world, {scenario.trajectories[shortest], fresh});
  EXPECT_EQ(user.score(scenario, {fresh}).front(), expert.utility(pair[1]));
  // The loop with the expert judging, and its corrections scored.
  EvalOptions options;
  options.iterations = 4;
  options.user = &user;
  options.feedback = FeedbackModel::kMixed;
  const EvalResult r = run_evaluation(dataset, options);
  EXPECT_EQ(r.ndcg1.size(), 4u);
  EXPECT_EQ(r.ndcg3, run_evaluation(dataset, options).ndcg3);
  COACTIVE_EXPECT_INPUT_ERROR(builtin_user("nobody"), "--user");
}

TEST(Figures, SvgLineAndBarCharts) {
  Figure line{"A <title> & more", "feedbacks", "nDCG@3", {{"tpp", {1, 2, 3}, {0.5, 0.6, 0.7}}, {"ref", {1, 2, 3}, {0.7, 0.5, 0.4}, true}}, {}};
  const std::string svg = render_svg(line);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_NE(svg.find("A &lt;title&gt; &amp; more"), std::string::npos);
  std::size_t polylines = 0, circles = 0;
  for (auto at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++polylines;
  for (auto at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(polylines, 2u);
  EXPECT_EQ(circles, 6u);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  Figure bars{"bars", "category", "nDCG", {{"a", {}, {0.2, 0.4}}, {"b", {}, {0.3, std::nan("")}}}, {"x", "y"}};
  const std::string bar_svg = render_svg(bars);
  std::size_t rects = 0;
  for (auto at = bar_svg.find("<rect x="); at != std::string::npos; at = bar_svg.find("<rect x=", at + 1)) ++rects;
  EXPECT_EQ(rects, 3u + 1u);  // three finite bars and the plot frame
}

TEST_F(SyntheticSuite, ExperimentsAndSplits) {
  Dataset dataset = read_dataset(dir.path());
  // The synthetic suite's test scenarios share environment and object with training.
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) EXPECT_EQ(s.split, s.role == "train" ? "train" : "same");
  featurize_dataset(dataset);
  EvalOptions base;
  base.iterations = 3;
  const ExperimentOutput regret = run_experiment("regret", dataset, base);
  ASSERT_EQ(regret.figures.size(), 1u);
  EXPECT_EQ(regret.data["run"]["regret"].size(), 3u);
  // The labels' regret, its control (the labels shuffled, dashed), its 1/sqrt(T) shape, and the
  // linear user's regret (Theorem 1's user).
  EXPECT_EQ(regret.figures[0].second.series.size(), 4u);
  EvalOptions shuffled = base;
  shuffled.shuffle_labels = true;
  const EvalResult control = run_evaluation(dataset, shuffled);
  EXPECT_EQ(regret.data["control"]["regret"].get<std::vector<double>>(), control.regret);
  EXPECT_EQ(regret.data["control"]["shuffle_labels"], true);
  EXPECT_NE(regret.data["control"]["regret"], regret.data["run"]["regret"]);
  EXPECT_EQ(regret.data["linear_user"]["regret"].size(), 3u);
  EXPECT_NEAR(regret.data["linear_user"]["regret_reference"]["w_star_r2"].get<double>(), 1.0, 1e-6);
  // Every run of a table has its control beside it.
  const ExperimentOutput algorithms = run_experiment("algorithms", dataset, base);
  ASSERT_EQ(algorithms.data["runs"].size(), 6u);
  for (const auto& r : algorithms.data["runs"]) {
    EXPECT_EQ(r["control"]["shuffle_labels"], true) << r["label"];
    EXPECT_EQ(r["control"]["learner"], r["learner"]);
    EXPECT_EQ(r["control"]["setting"], r["setting"]);
  }
  EXPECT_NE(algorithms.markdown.find("| control: mean |"), std::string::npos) << algorithms.markdown;
  // No task has a new-object, new-environment or new-both test scenario: no figures, rows of 0.
  const ExperimentOutput generalization = run_experiment("generalization", dataset, base);
  EXPECT_TRUE(generalization.figures.empty());
  EXPECT_NE(generalization.markdown.find("| new-object | 0 |"), std::string::npos) << generalization.markdown;
  // Every test scenario is of split "same": its curves are the overall curves.
  const EvalResult all = run_evaluation(dataset, base);
  ASSERT_EQ(all.by_split.size(), 1u);
  const auto& same = all.by_split.at("same");
  EXPECT_EQ(same.tasks, 2u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(same.ndcg1[i], all.ndcg1[i], 1e-12);
    EXPECT_NEAR(same.ndcg3[i], all.ndcg3[i], 1e-12);
  }
  EXPECT_NEAR(same.initial_ndcg1, all.initial_ndcg1, 1e-12);
  EXPECT_NEAR(same.initial_ndcg3, all.initial_ndcg3, 1e-12);
  base.test_split = "new-object";
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, base), "--split: no test scenario has the split 'new-object'");
  COACTIVE_EXPECT_INPUT_ERROR(run_experiment("shout", dataset, base), "experiment: unknown experiment 'shout'");
}

TEST_F(SyntheticSuite, StartPointAndChanceLevelRecomputedByHand) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 3;
  options.protocol = "held-out";
  for (const std::string learner : {"tpp", "manual"}) {
    options.learner = learner;
    const EvalResult r = run_evaluation(dataset, options);
    // t = 0, by hand: TPP starts at w = 0 (every score 0, the seeded tie rule orders them) and
    // Manual at its fixed scores; each task's test scenarios ranked with the start seed.
    double initial1 = 0.0, initial3 = 0.0, chance1 = 0.0, chance3 = 0.0;
    for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
      const auto tests = test_scenarios(dataset.tasks[t]);
      for (std::size_t j = 0; j < tests.size(); ++j) {
        const Scenario& s = *tests[j];
        const CandidateSet set{"", s.raw_features, &s.trajectories, &s.scene, s.world.get()};
        const Eigen::VectorXd scores =
            learner == "tpp" ? Eigen::VectorXd::Zero(s.raw_features.rows()) : ManualRanker().score(set);
        const auto order = rank_by_score(scores, derive_seed(derive_seed(options.seed ^ 0x1417ULL, t), j));
        const double weight = 1.0 / static_cast<double>(tests.size() * dataset.tasks.size());
        initial1 += ndcg_at_k(order, s.labels, 1) * weight;
        initial3 += ndcg_at_k(order, s.labels, 3) * weight;
        chance1 += expected_random_ndcg(s.labels, 1) * weight;
        chance3 += expected_random_ndcg(s.labels, 3) * weight;
      }
    }
    EXPECT_NEAR(r.initial_ndcg1, initial1, 1e-12) << learner;
    EXPECT_NEAR(r.initial_ndcg3, initial3, 1e-12) << learner;
    EXPECT_NEAR(r.chance_ndcg1, chance1, 1e-12) << learner;
    EXPECT_NEAR(r.chance_ndcg3, chance3, 1e-12) << learner;
    EXPECT_EQ(r.rounds, 3u * dataset.tasks.size());
    EXPECT_LE(r.feedbacks, r.rounds);
    // Teaching effort: one sequence per task; with a target of 0 every one reaches it before
    // any feedback.
    EXPECT_EQ(r.sequences, dataset.tasks.size());
    EvalOptions easy = options;
    easy.target_ndcg1 = 0.0;
    const EvalResult at_once = run_evaluation(dataset, easy);
    EXPECT_EQ(at_once.sequences_reaching_target, dataset.tasks.size());
    EXPECT_EQ(at_once.feedbacks_to_target_sum, 0u);
    // Manual does not learn: its start is its curve, and it reaches nDCG@1 = 1 at t = 0 or never.
    if (learner == "manual") {
      EvalOptions perfect = options;
      perfect.target_ndcg1 = 1.0;
      std::size_t reached = 0;
      for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
        const Scenario& s = *test_scenarios(dataset.tasks[t])[0];
        const CandidateSet set{"", s.raw_features, &s.trajectories, &s.scene, s.world.get()};
        bool at_one = false;
        for (std::size_t i = 0; i <= 3; ++i) {
          const std::uint64_t seed = i == 0 ? derive_seed(derive_seed(options.seed ^ 0x1417ULL, t), 0)
                                            : derive_seed(derive_seed(options.seed, t), i - 1);
          at_one = at_one || ndcg_at_k(rank_by_score(ManualRanker().score(set), seed), s.labels, 1) == 1.0;
        }
        reached += at_one ? 1 : 0;
      }
      const EvalResult strict = run_evaluation(dataset, perfect);
      EXPECT_EQ(strict.sequences_reaching_target, reached);
      EXPECT_EQ(strict.feedbacks_to_target_sum, 0u);
    }
    // Manual does not learn: its start is its curve.
    if (learner == "manual") {
      EXPECT_NEAR(r.ndcg1.front(), r.initial_ndcg1, 1e-12);
    }
  }
}

TEST_F(SyntheticSuite, ShuffledLabelsAreAPermutationOfEachScenariosJudgement) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 4;
  options.protocol = "held-out";
  options.learner = "manual";
  const EvalResult real = run_evaluation(dataset, options);
  options.shuffle_labels = true;
  const EvalResult shuffled = run_evaluation(dataset, options);
  const EvalResult again = run_evaluation(dataset, options);
  EXPECT_EQ(shuffled.ndcg3, again.ndcg3);
  // A permutation keeps each scenario's labels, so the chance level is the same; the fixed
  // Manual ranking, which follows the real preference, scores differently.
  EXPECT_NEAR(shuffled.chance_ndcg1, real.chance_ndcg1, 1e-12);
  EXPECT_NEAR(shuffled.chance_ndcg3, real.chance_ndcg3, 1e-12);
  EXPECT_NE(shuffled.ndcg3, real.ndcg3);
  // By hand: the labels of test scenario j of task t permuted by Fisher-Yates with the
  // generator seeded from (seed ^ 0x5b0ff, t, scenario index k).
  double manual1 = 0.0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    const auto& scenarios = dataset.tasks[t].scenarios;
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      const Scenario& s = scenarios[k];
      if (s.role != "test") continue;
      std::vector<double> labels = s.labels;
      Rng shuffle(derive_seed(derive_seed(options.seed ^ 0x5b0ffULL, t), k));
      for (std::size_t i = labels.size(); i > 1; --i) std::swap(labels[i - 1], labels[static_cast<std::size_t>(shuffle() % i)]);
      const CandidateSet set{"", s.raw_features, &s.trajectories, &s.scene, s.world.get()};
      const auto order = rank_by_score(ManualRanker().score(set), derive_seed(derive_seed(options.seed, t), 0));
      manual1 += ndcg_at_k(order, labels, 1) / static_cast<double>(dataset.tasks.size());
    }
  }
  EXPECT_NEAR(shuffled.ndcg1.front(), manual1, 1e-12);
  // Every seed draws its own permutation: seed 2 of a two-seed run is the run of seed 2 alone.
  options.seeds = 2;
  const EvalResult two = run_evaluation(dataset, options);
  options.seeds = 1;
  options.seed = 2;
  const EvalResult second = run_evaluation(dataset, options);
  ASSERT_EQ(two.per_seed.size(), 2u);
  EXPECT_DOUBLE_EQ(two.per_seed[1].second.first, second.mean_ndcg1);
  EXPECT_NE(second.ndcg3, shuffled.ndcg3);
}

TEST_F(SyntheticSuite, FreshPoolMeasuresCandidatesTheLearnerWasNeverShown) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 3;
  options.protocol = "fresh-pool";
  options.learner = "manual";
  const EvalResult r = run_evaluation(dataset, options);
  // By hand: each test scenario's candidates permuted with the generator of (seed ^ 0xf4e5b,
  // t, j); the last n - ceil(n / 2) are measured, ranked by Manual with the measurement seed.
  std::vector<double> ndcg1(3, 0.0);
  double chance1 = 0.0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    const auto tests = test_scenarios(dataset.tasks[t]);
    ASSERT_EQ(tests.size(), 1u);
    const Scenario& s = *tests[0];
    std::vector<std::size_t> order(s.trajectories.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    Rng split(derive_seed(derive_seed(options.seed ^ 0xf4e5bULL, t), 0));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[static_cast<std::size_t>(split() % i)]);
    std::vector<std::size_t> measured(order.begin() + static_cast<std::ptrdiff_t>((order.size() + 1) / 2), order.end());
    std::sort(measured.begin(), measured.end());
    ASSERT_EQ(measured.size(), s.trajectories.size() / 2);
    const CandidateSet whole{"", s.raw_features, &s.trajectories, &s.scene, s.world.get()};
    const Eigen::VectorXd all_scores = ManualRanker().score(whole);
    Eigen::VectorXd scores(static_cast<Eigen::Index>(measured.size()));
    std::vector<double> labels;
    for (std::size_t i = 0; i < measured.size(); ++i) {
      scores[static_cast<Eigen::Index>(i)] = all_scores[static_cast<Eigen::Index>(measured[i])];
      labels.push_back(s.labels[measured[i]]);
    }
    const std::uint64_t episode = derive_seed(derive_seed(options.seed, t), 0);
    for (std::size_t i = 0; i < 3; ++i)
      ndcg1[i] += ndcg_at_k(rank_by_score(scores, derive_seed(episode, i)), labels, 1) / 2.0;
    chance1 += expected_random_ndcg(labels, 1) / 2.0;
  }
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(r.ndcg1[i], ndcg1[i], 1e-12) << i;
  EXPECT_NEAR(r.chance_ndcg1, chance1, 1e-12);
  // Every learner runs it, untrained and pre-trained, deterministically.
  for (const std::string learner : {"tpp", "bayes-blocks", "oracle-svm"})
    for (const std::string setting : {"untrained", "pretrained"}) {
      options.learner = learner;
      options.setting = setting;
      const EvalResult a = run_evaluation(dataset, options);
      const EvalResult b = run_evaluation(dataset, options);
      EXPECT_EQ(a.ndcg1, b.ndcg1) << learner << " " << setting;
      EXPECT_EQ(a.ndcg1.size(), 3u);
    }
}

TEST_F(SyntheticSuite, ApproximateArgmaxInThePapersReadingPresentsTheRobotsBestOfFive) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 1;
  options.learner = "geometric";
  options.feedback = FeedbackModel::kApproximateArgmaxRobot;
  const EvalResult r = run_evaluation(dataset, options);
  // By hand: online, each test scenario's episode generator draws five candidates by partial
  // Fisher-Yates on the presented ranking; y_t is the drawn one ranked highest, and the regret
  // of round 1 is the best label minus y_t's.
  double regret = 0.0;
  std::size_t feedbacks = 0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    const Scenario& s = *test_scenarios(dataset.tasks[t])[0];
    const std::uint64_t episode = derive_seed(derive_seed(options.seed, t), 0);
    Rng rng(episode);
    const CandidateSet set{"", s.raw_features, &s.trajectories, &s.scene, s.world.get()};
    const auto order = rank_by_score(GeometricRanker().score(set), derive_seed(episode ^ 0x5eedULL, 0));
    std::vector<std::size_t> pool = order;
    for (std::size_t i = 0; i < 5; ++i) std::swap(pool[i], pool[i + static_cast<std::size_t>(rng() % (pool.size() - i))]);
    pool.resize(5);
    std::size_t top = pool[0], best = pool[0];
    for (const std::size_t c : pool) {
      if (std::find(order.begin(), order.end(), c) < std::find(order.begin(), order.end(), top)) top = c;
      if (s.labels[c] > s.labels[best]) best = c;
    }
    regret += (*std::max_element(s.labels.begin(), s.labels.end()) - s.labels[top]) / 2.0;
    feedbacks += s.labels[best] > s.labels[top] ? 1 : 0;
  }
  EXPECT_NEAR(r.regret.front(), regret, 1e-12);
  EXPECT_EQ(r.feedbacks, feedbacks);
  EXPECT_EQ(parse_feedback_model("approximate-argmax-robot"), FeedbackModel::kApproximateArgmaxRobot);
}

TEST_F(SyntheticSuite, EveryLearnerRunsEveryProtocolAndBadOptionsAreNamed) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 2;
  for (const std::string& learner : feedback_learner_names())
    for (const std::string protocol : {"online", "held-out", "fresh-pool"}) {
      options.learner = learner;
      options.protocol = protocol;
      options.mmp_c_grid = {1.0};
      const EvalResult r = run_evaluation(dataset, options);
      ASSERT_EQ(r.ndcg1.size(), 2u) << learner << " " << protocol;
      for (const double v : r.ndcg1) EXPECT_TRUE(v >= 0.0 && v <= 1.0) << learner << " " << protocol;
    }
  // Online, pre-trained with the task left out: as many pre-trainings as tasks, each without
  // the task; with two tasks it differs from pre-training on both.
  options.learner = "tpp";
  options.protocol = "online";
  options.setting = "pretrained";
  options.pretraining = "other-tasks";
  EXPECT_EQ(pretraining_tasks(options), "other-tasks");
  const EvalResult left_out = run_evaluation(dataset, options);
  options.pretraining = "all-tasks";
  const EvalResult all = run_evaluation(dataset, options);
  EXPECT_EQ(left_out.ndcg1.size(), all.ndcg1.size());
  options.pretraining = "";
  EXPECT_EQ(pretraining_tasks(options), "all-tasks");
  options.protocol = "held-out";
  EXPECT_EQ(pretraining_tasks(options), "other-tasks");
  options.pretraining = "some-tasks";
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--pretrain-on: expected all-tasks or other-tasks");
  options.pretraining = "";
  options.learner = "perceptron";
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, options), "--learner: unknown learner 'perceptron'");
}

TEST_F(SyntheticSuite, LinearUserIsLinearInTheFeaturesAndTheTheoremsReferenceRecoversIt) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  LinearUser linear(dataset);
  std::vector<std::string> names;
  const FeatureScaling scaling = training_scaling(dataset, names);
  // Within a scenario, score differences are k w* . (phi'_i - phi'_j) for one k > 0, and the
  // candidates span [1, 5] in the widest scenario.
  double lowest = 5.0, highest = 1.0;
  std::optional<double> k;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      const std::vector<double> u = linear.score(s, s.trajectories);
      const Eigen::MatrixXd phi = scaling.apply_rows(s.raw_features);
      for (std::size_t i = 1; i < u.size(); ++i) {
        const double model = linear.weights().dot((phi.row(static_cast<Eigen::Index>(i)) - phi.row(0)).transpose());
        if (!k && std::abs(model) > 1e-9) k = (u[i] - u[0]) / model;
        if (k) {
          EXPECT_NEAR(u[i] - u[0], *k * model, 1e-9);
        }
      }
      for (const double v : u) lowest = std::min(lowest, v), highest = std::max(highest, v);
      // A trajectory it has not seen (the same path under another id) gets the same score.
      Trajectory renamed = s.trajectories[3];
      renamed.id = "renamed";
      EXPECT_NEAR(linear.score(s, {renamed}).front(), u[3], 1e-9);
    }
  ASSERT_TRUE(k && *k > 0.0);
  EXPECT_NEAR(lowest, 1.0, 1e-12);
  EXPECT_NEAR(highest, 5.0, 1e-12);
  EXPECT_GT(linear.labels_r2(), 0.0);
  EXPECT_LT(linear.labels_r2(), 1.0);
  // The regret reference of a run with it recovers a linear judgement: R^2 = 1.
  EvalOptions options;
  options.iterations = 4;
  options.user = &linear;
  const EvalResult r = run_evaluation(dataset, options);
  ASSERT_TRUE(r.regret_reference);
  EXPECT_NEAR(r.regret_reference->w_star_r2, 1.0, 1e-6);
  // With 40 candidates and 271 features many w fit; the reference's (nearly minimum-norm)
  // one is no longer than the user's own k w*.
  EXPECT_LE(r.regret_reference->w_star_norm, *k * linear.weights().norm() * (1.0 + 1e-6));
  EXPECT_GT(r.regret_reference->w_star_norm, 0.0);
  // alpha counting the rounds without feedback is never above alpha over the feedbacks alone.
  EvalOptions labels;
  labels.iterations = 6;
  labels.feedback = FeedbackModel::kClickOneFromFive;
  const EvalResult l = run_evaluation(dataset, labels);
  ASSERT_TRUE(l.regret_reference);
  EXPECT_GE(l.regret_reference->alpha_all_rounds_samples, l.regret_reference->alpha_samples);
  EXPECT_LE(l.regret_reference->alpha_all_rounds, l.regret_reference->alpha + 1e-12);
}

TEST(RuleUser, TermsAndRulesRecomputedByHand) {
  RuleTerm larger{0, "a", true, 1.0, 2.0};
  EXPECT_DOUBLE_EQ(larger.violation(0.5), 0.0);
  EXPECT_DOUBLE_EQ(larger.violation(1.0), 0.0);
  EXPECT_DOUBLE_EQ(larger.violation(2.0), 0.5);
  EXPECT_DOUBLE_EQ(larger.violation(9.0), 1.0);
  RuleTerm smaller{1, "b", false, 0.0, 0.5};
  EXPECT_DOUBLE_EQ(smaller.violation(0.1), 0.0);
  EXPECT_DOUBLE_EQ(smaller.violation(-0.125), 0.25);
  // An interaction offends only as far as both terms do, and a condition on the held object
  // switches the rule off for other objects.
  PreferenceRule rule{{larger, smaller}, std::size_t{4}, "liquid", 0.8};
  Eigen::RowVectorXd phi(2);
  phi << 2.0, -0.125;
  const AttributeMask liquid = AttributeMask{1} << 4;
  EXPECT_DOUBLE_EQ(rule.penalty(phi, liquid), 0.8 * 0.5 * 0.25);
  EXPECT_DOUBLE_EQ(rule.penalty(phi, AttributeMask{1}), 0.0);
  phi << 2.0, 0.3;
  EXPECT_DOUBLE_EQ(rule.penalty(phi, liquid), 0.0);
  EXPECT_EQ(rule.describe(), "0.8 when a > 1 (full at 3) and b < 0 (full at -0.5), only when holding liquid");
}

TEST(RuleUser, NamesCarryTheSeed) {
  EXPECT_EQ(rule_user_seed("rules-12"), 12u);
  EXPECT_FALSE(rule_user_seed("expert").has_value());
  COACTIVE_EXPECT_INPUT_ERROR(rule_user_seed("rules-x"), "--user: 'rules-x': a rule user is rules-N, N a whole number");
  COACTIVE_EXPECT_INPUT_ERROR(rule_user_seed("rules-"), "--user: 'rules-': a rule user is rules-N");
}

TEST_F(SyntheticSuite, RuleUsersAreSeededNotLinearAndScoreNewTrajectoriesAlike) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  RuleUser user(dataset, 5), again(dataset, 5), other(dataset, 6);
  EXPECT_EQ(user.name(), "rules-5");
  ASSERT_EQ(user.rules().size(), 7u);
  std::vector<std::string> described, described_other;
  for (const PreferenceRule& r : user.rules()) described.push_back(r.describe());
  for (const PreferenceRule& r : other.rules()) described_other.push_back(r.describe());
  EXPECT_NE(described, described_other);
  const std::vector<FeatureInfo> table = feature_table(dataset.vocabulary);
  for (std::size_t k = 0; k < user.rules().size(); ++k) {
    const PreferenceRule& r = user.rules()[k];
    EXPECT_EQ(r.describe(), again.rules()[k].describe());
    EXPECT_EQ(r.terms.size(), k < 4 ? 1u : 2u);
    EXPECT_GE(r.weight, 0.4);
    EXPECT_LE(r.weight, 1.0);
    for (const RuleTerm& t : r.terms) {
      EXPECT_EQ(t.feature, table[static_cast<std::size_t>(t.dimension)].name);
      EXPECT_GT(t.width, 0.0);
    }
  }
  std::vector<std::vector<double>> scores, linear_scores;
  LinearUser linear(dataset);
  bool spread = false;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      const std::vector<double> u = user.score(s, s.trajectories);
      EXPECT_EQ(again.score(s, s.trajectories), u);
      for (std::size_t i = 0; i < u.size(); ++i) {
        // The worst offence weighs 3, the mean of all 1: recomputed from the rules.
        double worst = 0.0, sum = 0.0;
        for (const PreferenceRule& r : user.rules()) {
          const double p = r.penalty(s.raw_features.row(static_cast<Eigen::Index>(i)), s.scene.manipulated.attributes);
          worst = std::max(worst, p);
          sum += p;
        }
        EXPECT_NEAR(u[i], 5.0 - 3.0 * worst - sum / 7.0, 1e-12);
        EXPECT_GE(u[i], 1.0);
        EXPECT_LE(u[i], 5.0);
      }
      spread = spread || *std::max_element(u.begin(), u.end()) > *std::min_element(u.begin(), u.end());
      // A trajectory it has not seen (the same path under another id) is featurised anew and
      // gets the same score.
      Trajectory renamed = s.trajectories[2];
      renamed.id = "renamed";
      EXPECT_NEAR(user.score(s, {renamed}).front(), u[2], 1e-9);
      scores.push_back(u);
      linear_scores.push_back(linear.score(s, s.trajectories));
    }
  EXPECT_TRUE(spread);
  // The linear user is exactly linear in phi. (With 40 candidates and 271 features any
  // judgement fits here, the rule user's too; the report measures its R^2 on the suites.)
  EXPECT_NEAR(linear_fit_r2(dataset, linear_scores), 1.0, 1e-6);
  EXPECT_GT(linear_fit_r2(dataset, scores), 0.0);
  // It is a user of the evaluation like any other.
  EvalOptions options;
  options.iterations = 3;
  options.protocol = "held-out";
  options.user = &user;
  const EvalResult r = run_evaluation(dataset, options);
  EXPECT_EQ(r.ndcg1.size(), 3u);
  EXPECT_GT(r.chance_ndcg1, 0.0);
}

TEST_F(SyntheticSuite, APopulationPriorPreTrainsWithOtherUsersFeedback) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  EvalOptions own;
  own.iterations = 4;
  own.protocol = "held-out";
  own.setting = "pretrained";
  own.pretraining = "all-tasks";
  const EvalResult reference = run_evaluation(dataset, own);
  // A population of one whose judgement is the user's own (the labels) pre-trains exactly as
  // the user does: the same numbers.
  LabelUser labels;
  EvalOptions same = own;
  same.population = {&labels};
  const EvalResult r = run_evaluation(dataset, same);
  EXPECT_EQ(r.initial_ndcg1, reference.initial_ndcg1);
  EXPECT_EQ(r.ndcg1, reference.ndcg1);
  EXPECT_EQ(r.ndcg3, reference.ndcg3);
  // Another population (a rule user) starts the learner elsewhere; the user's own feedback
  // and the measure are unchanged, so only the pre-training can differ.
  RuleUser rules(dataset, 2);
  EvalOptions other = own;
  other.population = {&rules};
  const EvalResult o = run_evaluation(dataset, other);
  EXPECT_EQ(o.chance_ndcg1, reference.chance_ndcg1);
  EXPECT_NE(o.ndcg1, reference.ndcg1);
  // Oracle-svm pre-trained on the population's labels is the Oracle-svm trained on them.
  EvalOptions oracle = same;
  oracle.learner = "oracle-svm";
  EvalOptions oracle_own = own;
  oracle_own.learner = "oracle-svm";
  EXPECT_EQ(run_evaluation(dataset, oracle).ndcg1, run_evaluation(dataset, oracle_own).ndcg1);
  // Refused: untrained, and corrections (the population answers re-rank feedback only).
  EvalOptions untrained = same;
  untrained.setting = "untrained";
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, untrained), "--population: a population pre-trains the learner");
  EvalOptions corrections = same;
  corrections.feedback = FeedbackModel::kWaypointCorrection;
  COACTIVE_EXPECT_INPUT_ERROR(run_evaluation(dataset, corrections), "--population: the population's feedback is re-rank");
}

TEST_F(SyntheticSuite, AMemoizedUserScoresEachScenarioOnce) {
  Dataset dataset = read_dataset(dir.path());
  featurize_dataset(dataset);
  struct Counting : UserModel {
    std::size_t calls = 0;
    std::string name() const override { return "counting"; }
    bool scores_new_trajectories() const override { return true; }
    std::vector<double> score(const Scenario& s, const std::vector<Trajectory>& trajectories) override {
      ++calls;
      std::vector<double> out;
      for (const Trajectory& t : trajectories) out.push_back(1.0 + static_cast<double>(t.waypoints.size() % 5) + (s.role == "test"));
      return out;
    }
  } inner;
  MemoizedUser user(inner);
  EXPECT_EQ(user.name(), "counting");
  const Scenario& s = dataset.tasks[0].scenarios[0];
  const std::vector<double> first = user.score(s, s.trajectories);
  EXPECT_EQ(user.score(s, s.trajectories), first);
  EXPECT_EQ(inner.calls, 1u);
  // Anything but the scenario's own set, in order, is passed on each time.
  user.score(s, {s.trajectories[1]});
  user.score(s, {s.trajectories[1]});
  EXPECT_EQ(inner.calls, 3u);
  const Scenario& other = dataset.tasks[1].scenarios[1];
  EXPECT_EQ(user.score(other, other.trajectories), inner.score(other, other.trajectories));
  EXPECT_EQ(inner.calls, 5u);
}

TEST_F(SyntheticSuite, BadInputNamesTheFileAndEntry) {
  const auto labels = dir.path() / "t0s0" / "labels.json";
  auto doc = nlohmann::json::parse(testing::read_text(labels));
  const std::string first = doc["labels"].begin().key();
  doc["labels"][first] = 7;
  dir.write("t0s0/labels.json", doc.dump());
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "labels\\.json: labels\\." + first + ": a label is a whole number from 1 to 5");
  doc["labels"].erase(first);
  dir.write("t0s0/labels.json", doc.dump());
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "labels\\.json: labels\\." + first + ": the trajectory has no label");
  doc["labels"][first] = 3;
  dir.write("t0s0/labels.json", doc.dump());
  std::filesystem::remove(dir.path() / "t1s1" / "trajectories.json");
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "suite\\.json: tasks\\[1\\]\\.scenarios\\[1\\]\\.trajectories: the file .* does not exist");
}

}  // namespace
}  // namespace coactive

namespace coactive {
namespace {

TEST(FeatureArrays, NpyFilesFollowTheFormatAndReadBack) {
  testing::TempDir dir;
  Eigen::MatrixXd m(2, 3);
  m << 1.5, -2.0, 3.25, 0.0, 1e-300, -7.0;
  write_npy(dir.path() / "m.npy", m);
  const std::string bytes = testing::read_text(dir.path() / "m.npy");
  // The .npy format 1.0: magic, version, a little-endian header length, a header padded to a
  // multiple of 64 bytes (with the 10 before it) ending in a newline, then the data.
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), std::string("\x93NUMPY", 6));
  EXPECT_EQ(bytes[6], '\x01');
  EXPECT_EQ(bytes[7], '\x00');
  const std::size_t length = static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  EXPECT_EQ((10 + length) % 64, 0u);
  EXPECT_EQ(bytes[10 + length - 1], '\n');
  EXPECT_NE(bytes.find("'shape': (2, 3)"), std::string::npos);
  EXPECT_EQ(bytes.size(), 10 + length + 6 * sizeof(double));
  double first = 0.0, second = 0.0;  // row-major: m(0, 0), then m(0, 1)
  std::memcpy(&first, bytes.data() + 10 + length, sizeof(double));
  std::memcpy(&second, bytes.data() + 10 + length + sizeof(double), sizeof(double));
  EXPECT_EQ(first, 1.5);
  EXPECT_EQ(second, -2.0);
  EXPECT_EQ(read_npy(dir.path() / "m.npy"), m);
  dir.write("short.npy", bytes.substr(0, bytes.size() - 8));
  COACTIVE_EXPECT_INPUT_ERROR(read_npy(dir.path() / "short.npy"), "short\\.npy: the file holds 40 bytes of data, the shape needs 48");
  dir.write("text.npy", "hello");
  COACTIVE_EXPECT_INPUT_ERROR(read_npy(dir.path() / "text.npy"), "text\\.npy: not a NumPy \\.npy file");
}

TEST(FeatureArrays, EvalReadsTheArraysBesideADatasetOnlyWhileTheyHold) {
  testing::TempDir dir;
  testing::write_synthetic_suite(dir);
  Dataset computed = read_dataset(dir.path());
  featurize_dataset(computed);
  write_feature_arrays(computed);
  const Eigen::MatrixXd all = read_npy(dir.path() / "features.npy");
  EXPECT_EQ(all.rows(), 40);
  EXPECT_EQ(all.cols(), 271);
  EXPECT_EQ(read_npy(dir.path() / "labels.npy").col(0).head(10),
            Eigen::Map<const Eigen::VectorXd>(computed.tasks[0].scenarios[0].labels.data(), 10));
  Dataset cached = read_dataset(dir.path());
  const FeaturizeReport report = featurize_dataset_cached(cached);
  EXPECT_TRUE(report.from_arrays);
  EXPECT_TRUE(report.stale.empty());
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t s = 0; s < 2; ++s)
      EXPECT_EQ(cached.tasks[t].scenarios[s].raw_features, computed.tasks[t].scenarios[s].raw_features);
  // Arrays that are not what this build computes (here: the first candidate of the second
  // scenario changed) are not used, and say why.
  Eigen::MatrixXd tampered = all;
  tampered(10, 5) += 1.0;
  write_npy(dir.path() / "features.npy", tampered);
  Dataset again = read_dataset(dir.path());
  const FeaturizeReport stale = featurize_dataset_cached(again);
  EXPECT_FALSE(stale.from_arrays);
  EXPECT_NE(stale.stale.find("task0/t0s1: the stored features of trajectory"), std::string::npos) << stale.stale;
  EXPECT_EQ(again.tasks[0].scenarios[1].raw_features, computed.tasks[0].scenarios[1].raw_features);
  // Another layout (a label file changed the ids, or the code's feature table) is stale too.
  auto index = nlohmann::json::parse(testing::read_text(dir.path() / "features.json"));
  index["names"][0] = "something.else";
  dir.write("features.json", index.dump());
  write_npy(dir.path() / "features.npy", all);
  Dataset renamed = read_dataset(dir.path());
  EXPECT_NE(featurize_dataset_cached(renamed).stale.find("names: differs"), std::string::npos);
}

}  // namespace
}  // namespace coactive
