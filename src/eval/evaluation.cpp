#include "coactive/eval/evaluation.h"

#include <algorithm>

#include "coactive/core/error.h"
#include "coactive/features/features.h"
#include "coactive/features/scaling.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/svm_rank.h"

namespace coactive {

FeedbackModel parse_feedback_model(const std::string& name, const std::string& field) {
  if (name == "click-one-to-replace-top") return FeedbackModel::kClickOneToReplaceTop;
  if (name == "click-one-from-5") return FeedbackModel::kClickOneFromFive;
  if (name == "approximate-argmax") return FeedbackModel::kApproximateArgmax;
  throw InputError("", field,
                   "unknown feedback model '" + name +
                       "' (expected click-one-to-replace-top, click-one-from-5 or approximate-argmax)");
}

const char* feedback_model_name(FeedbackModel model) {
  switch (model) {
    case FeedbackModel::kClickOneToReplaceTop: return "click-one-to-replace-top";
    case FeedbackModel::kClickOneFromFive: return "click-one-from-5";
    case FeedbackModel::kApproximateArgmax: return "approximate-argmax";
  }
  return "?";
}

std::optional<std::size_t> user_feedback(FeedbackModel model, const std::vector<std::size_t>& order,
                                         const std::vector<double>& user_scores, Rng& rng) {
  if (order.empty()) return std::nullopt;
  const std::size_t top = order.front();
  const double top_score = user_scores[top];
  switch (model) {
    case FeedbackModel::kClickOneToReplaceTop:
      for (std::size_t r = 1; r < order.size(); ++r)
        if (user_scores[order[r]] > top_score) return order[r];
      return std::nullopt;
    case FeedbackModel::kClickOneFromFive: {
      std::size_t best = top;
      for (std::size_t r = 1; r < std::min<std::size_t>(5, order.size()); ++r)
        if (user_scores[order[r]] > user_scores[best]) best = order[r];
      if (best == top) return std::nullopt;
      return best;
    }
    case FeedbackModel::kApproximateArgmax: {
      // Five distinct candidates uniformly at random (partial Fisher-Yates on the ranking).
      std::vector<std::size_t> pool = order;
      const std::size_t draws = std::min<std::size_t>(5, pool.size());
      for (std::size_t i = 0; i < draws; ++i) std::swap(pool[i], pool[i + static_cast<std::size_t>(rng() % (pool.size() - i))]);
      std::size_t best = pool[0];
      for (std::size_t i = 1; i < draws; ++i)
        if (user_scores[pool[i]] > user_scores[best]) best = pool[i];
      if (!(user_scores[best] > top_score)) return std::nullopt;
      return best;
    }
  }
  return std::nullopt;
}

namespace {

std::unique_ptr<Learner> make_learner(const std::string& name, std::size_t dimensions) {
  if (name == "tpp") return std::make_unique<TrajectoryPreferencePerceptron>(dimensions);
  if (name == "geometric") return std::make_unique<GeometricRanker>();
  if (name == "manual") return std::make_unique<ManualRanker>();
  throw InputError("", "--learner", "unknown learner '" + name + "' (available: tpp, geometric, manual, oracle-svm)");
}

struct ScaledScenario {
  const Scenario* scenario;
  CandidateSet set;
};

/// One coactive round on a scenario: rank, present the top, take feedback, update.
/// Returns the regret of the presented top (best label minus its label).
double coactive_round(Learner& learner, const ScaledScenario& s, FeedbackModel feedback, std::uint64_t seed, Rng& rng,
                      bool& gave_feedback) {
  const auto order = rank_by_score(learner.score(s.set), seed);
  const auto choice = user_feedback(feedback, order, s.scenario->labels, rng);
  gave_feedback = choice.has_value();
  if (choice)
    learner.update({s.set.context, s.set.phi.row(static_cast<Eigen::Index>(order.front())).transpose(),
                    s.set.phi.row(static_cast<Eigen::Index>(*choice)).transpose(), feedback_model_name(feedback)});
  const double best = *std::max_element(s.scenario->labels.begin(), s.scenario->labels.end());
  return best - s.scenario->labels[order.front()];
}

/// One scaling for the suite, fitted on the candidates of every training scenario.
FeatureScaling suite_scaling(const Dataset& dataset) {
  const std::size_t dims = object_feature_count(dataset.vocabulary) + kEnvironmentFeatureCount;
  std::vector<std::string> names;
  for (const auto& f : feature_table(dataset.vocabulary)) names.push_back(f.name);
  Eigen::Index rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios)
      if (s.role == "train") rows += s.raw_features.rows();
  Eigen::MatrixXd fitting(rows, static_cast<Eigen::Index>(dims));
  rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios)
      if (s.role == "train") {
        fitting.middleRows(rows, s.raw_features.rows()) = s.raw_features;
        rows += s.raw_features.rows();
      }
  return FeatureScaling::fit(fitting, names);
}

}  // namespace

std::unique_ptr<TrajectoryPreferencePerceptron> train_tpp(const Dataset& dataset, const EvalOptions& options,
                                                          FeatureScaling& scaling) {
  if (options.iterations == 0) throw InputError("", "--iterations", "must be at least 1");
  scaling = suite_scaling(dataset);
  auto tpp = std::make_unique<TrajectoryPreferencePerceptron>(scaling.names.size());
  bool unused = false;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    Rng rng(derive_seed(options.seed, t));
    std::vector<ScaledScenario> train;
    for (const Scenario& s : dataset.tasks[t].scenarios)
      if (s.role == "train")
        train.push_back({&s, CandidateSet{dataset.tasks[t].id + "/" + s.id, scaling.apply_rows(s.raw_features), &s.trajectories,
                                          &s.scene, s.world.get()}});
    for (std::size_t i = 0; i < options.iterations; ++i)
      coactive_round(*tpp, train[i % train.size()], options.feedback, derive_seed(derive_seed(options.seed ^ 0x9a11ULL, t), i),
                     rng, unused);
  }
  return tpp;
}

EvalResult run_evaluation(const Dataset& dataset, const EvalOptions& options) {
  if (options.setting != "untrained" && options.setting != "pretrained")
    throw InputError("", "--setting", "expected untrained or pretrained, got '" + options.setting + "'");
  if (options.iterations == 0) throw InputError("", "--iterations", "must be at least 1");
  const std::size_t dims = object_feature_count(dataset.vocabulary) + kEnvironmentFeatureCount;
  const FeatureScaling scaling = suite_scaling(dataset);
  std::vector<std::vector<ScaledScenario>> train(dataset.tasks.size()), test(dataset.tasks.size());
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t)
    for (const Scenario& s : dataset.tasks[t].scenarios)
      (s.role == "train" ? train[t] : test[t])
          .push_back({&s, CandidateSet{dataset.tasks[t].id + "/" + s.id, scaling.apply_rows(s.raw_features), &s.trajectories,
                                       &s.scene, s.world.get()}});

  EvalResult result;
  const std::size_t T = options.iterations;
  result.ndcg1.assign(T, 0.0);
  result.ndcg3.assign(T, 0.0);
  result.regret.assign(T, 0.0);
  std::map<std::string, std::pair<double, double>> category_sum;
  std::map<std::string, std::size_t> category_count;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    Rng rng(derive_seed(options.seed, t));
    std::unique_ptr<Learner> learner;
    if (options.learner == "oracle-svm") {
      // Trained on the expert labels of the task's training scenarios (and, pretrained, of
      // every task's); it never learns from feedback.
      std::vector<LabelledSet> labelled;
      for (std::size_t other = 0; other < dataset.tasks.size(); ++other)
        if (other == t || options.setting == "pretrained")
          for (const ScaledScenario& s : train[other]) labelled.push_back({s.set.phi, s.scenario->labels});
      learner = std::make_unique<OracleSvm>(labelled);
    } else {
      learner = make_learner(options.learner, dims);
    }
    bool unused = false;
    if (options.setting == "pretrained" && options.learner != "oracle-svm")
      for (std::size_t other = 0; other < dataset.tasks.size(); ++other) {
        if (other == t) continue;
        for (std::size_t i = 0; i < T; ++i)
          coactive_round(*learner, train[other][i % train[other].size()], options.feedback,
                         derive_seed(derive_seed(options.seed ^ 0x9a11ULL, other), i), rng, unused);
      }
    double regret_sum = 0.0, n1_sum = 0.0, n3_sum = 0.0;
    for (std::size_t i = 0; i < T; ++i) {
      bool gave = false;
      regret_sum += coactive_round(*learner, train[t][i % train[t].size()], options.feedback,
                                   derive_seed(derive_seed(options.seed ^ 0x5eedULL, t), i), rng, gave);
      result.feedbacks += gave ? 1 : 0;
      double n1 = 0.0, n3 = 0.0;
      for (const ScaledScenario& s : test[t]) {
        const auto order = rank_by_score(learner->score(s.set), derive_seed(derive_seed(options.seed, t), i));
        n1 += ndcg_at_k(order, s.scenario->labels, 1);
        n3 += ndcg_at_k(order, s.scenario->labels, 3);
      }
      n1 /= static_cast<double>(test[t].size());
      n3 /= static_cast<double>(test[t].size());
      result.ndcg1[i] += n1 / static_cast<double>(dataset.tasks.size());
      result.ndcg3[i] += n3 / static_cast<double>(dataset.tasks.size());
      result.regret[i] += regret_sum / static_cast<double>(i + 1) / static_cast<double>(dataset.tasks.size());
      n1_sum += n1;
      n3_sum += n3;
    }
    auto& sum = category_sum[dataset.tasks[t].category];
    sum.first += n1_sum / static_cast<double>(T);
    sum.second += n3_sum / static_cast<double>(T);
    ++category_count[dataset.tasks[t].category];
  }
  for (std::size_t i = 0; i < T; ++i) {
    result.mean_ndcg1 += result.ndcg1[i] / static_cast<double>(T);
    result.mean_ndcg3 += result.ndcg3[i] / static_cast<double>(T);
  }
  for (const auto& [category, sum] : category_sum)
    result.by_category[category] = {sum.first / static_cast<double>(category_count[category]),
                                    sum.second / static_cast<double>(category_count[category])};
  return result;
}

}  // namespace coactive
