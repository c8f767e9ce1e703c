#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coactive/core/random.h"
#include "coactive/eval/dataset.h"
#include "coactive/features/scaling.h"
#include "coactive/learning/learner.h"

namespace coactive {

/// How a (simulated) user answers a ranking (paper, section 6). The user's judgement is a
/// score per candidate (the Likert labels of a dataset).
enum class FeedbackModel {
  kClickOneToReplaceTop,  ///< scan from the top, click the first candidate better than the top one
  kClickOneFromFive,      ///< watch the top 5, pick the best
  kApproximateArgmax,     ///< 5 candidates drawn at random, pick the best
};

/// "click-one-to-replace-top", "click-one-from-5" or "approximate-argmax".
/// @throws InputError naming `field` for other names
FeedbackModel parse_feedback_model(const std::string& name, const std::string& field = "--feedback");
const char* feedback_model_name(FeedbackModel model);

/// The candidate the user gives as y_bar for a ranking `order` (best first), or nothing when
/// the user prefers none to the top one. Ties in the user's score go to the higher-ranked
/// candidate (for approximate-argmax, to the first candidate drawn).
std::optional<std::size_t> user_feedback(FeedbackModel model, const std::vector<std::size_t>& order,
                                         const std::vector<double>& user_scores, Rng& rng);

/// An experiment of the coactive loop on a dataset (docs/protocol.md).
struct EvalOptions {
  std::string learner = "tpp";  ///< "tpp" or "geometric"
  FeedbackModel feedback = FeedbackModel::kClickOneToReplaceTop;
  std::string setting = "untrained";  ///< "untrained" or "pretrained"
  std::size_t iterations = 20;
  std::uint64_t seed = 1;
};

struct EvalResult {
  std::vector<double> ndcg1, ndcg3;  ///< mean over tasks, one per iteration (after its feedback)
  double mean_ndcg1 = 0.0, mean_ndcg3 = 0.0;  ///< averaged over the iterations
  std::map<std::string, std::pair<double, double>> by_category;  ///< mean nDCG@1, nDCG@3 per category
  std::vector<double> regret;  ///< average regret REG_t of the presented top trajectories, per iteration
  std::size_t feedbacks = 0;   ///< iterations in which the user gave feedback, over all tasks
};

/// Trains a TPP by the coactive loop on the training scenarios of every task (`iterations`
/// rounds per task, the scenarios in turn, the labels as the user), with the suite's scaling
/// (returned in `scaling`).
/// @pre featurize_dataset(dataset) was called
std::unique_ptr<TrajectoryPreferencePerceptron> train_tpp(const Dataset& dataset, const EvalOptions& options,
                                                          FeatureScaling& scaling);

/// Runs the protocol: per task, the learner starts at w = 0 (untrained) or from the coactive
/// loop on the other tasks' training scenarios (pretrained); each iteration presents the
/// ranking of a training scenario (in turn), takes the user's feedback and updates; nDCG@1 and
/// @3 are measured on the task's test scenarios after every iteration.
/// @pre featurize_dataset(dataset) was called
/// @throws InputError for an unknown learner or setting
EvalResult run_evaluation(const Dataset& dataset, const EvalOptions& options);

}  // namespace coactive
