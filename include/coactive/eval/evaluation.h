#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coactive/core/random.h"
#include "coactive/eval/dataset.h"
#include "coactive/eval/user_model.h"
#include "coactive/features/feature_sets.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/learner.h"
#include "coactive/planning/sampler.h"

namespace coactive {

/// How a (simulated) user answers a ranking (paper, section 6; docs/protocol.md).
enum class FeedbackModel {
  kClickOneToReplaceTop,  ///< scan from the top, click the first candidate better than the top one
  kClickOneFromFive,      ///< watch the top 5, pick the best
  kApproximateArgmax,     ///< 5 candidates drawn at random, pick the best; y_t stays the robot's top
  /// The paper's reading of approximate-argmax: the robot's own argmax is approximate (its best
  /// of 5 candidates drawn at random is y_t, what it presents); the user picks the best of the 5
  kApproximateArgmaxRobot,
  kWaypointCorrection,    ///< move the most offending waypoint of the top one; the robot re-plans through it
  kMixed,                 ///< click-one-from-5 when one of the top 5 is better (by more than the margin), else a waypoint correction
};

/// "click-one-to-replace-top", "click-one-from-5", "approximate-argmax",
/// "approximate-argmax-robot", "waypoint-correction" or "mixed".
/// @throws InputError naming `field` for other names
FeedbackModel parse_feedback_model(const std::string& name, const std::string& field = "--feedback");
const char* feedback_model_name(FeedbackModel model);

/// The re-rank feedback models: the candidate the user gives as y_bar for a ranking `order`
/// (best first), or nothing when the user prefers none to the top one. Ties in the user's
/// score go to the higher-ranked candidate (for approximate-argmax, to the first drawn).
/// A candidate counts as preferred to the top only when its score is above the top's by more
/// than `margin` (the user's indifference, >= 0).
/// @pre model is not kWaypointCorrection, kMixed or kApproximateArgmaxRobot
std::optional<std::size_t> user_feedback(FeedbackModel model, const std::vector<std::size_t>& order,
                                         const std::vector<double>& user_scores, Rng& rng, double margin = 0.0);

/// A simulated waypoint correction (docs/protocol.md): the user compares the top candidate
/// with the one they score best (ties to the higher rank) and, where the held object's paths
/// differ most (largest distance between waypoints at the same fraction of the path), moves the top trajectory's
/// waypoint to the best one's configuration; the robot re-plans through it. A user who can
/// score new trajectories (`score_new` set) tries the `tries` most offending waypoints and
/// keeps the correction they score best, if it beats the top; without `score_new` (the
/// dataset's labels) the user gives the first of them, most offending first, that the robot
/// can plan. Nothing when the top is already the user's best, or their best is not above the
/// top by more than `margin`; a scored correction must beat the top by more than `margin` too.
/// Deterministic by planner.seed.
struct WaypointCorrection {
  std::optional<Trajectory> trajectory;  ///< y_bar, when the user corrected and the re-plan succeeded
  std::optional<double> score;           ///< the user's score of it, when the user can score it
  std::optional<std::size_t> scored;     ///< which call of `score_new` (0, 1, ...) scored it, when it was scored
  bool replan_failed = false;            ///< the user wanted a correction the robot could not plan
};
WaypointCorrection simulate_waypoint_correction(const Scenario& scenario, const std::vector<std::size_t>& order,
                                                const std::vector<double>& user_scores,
                                                const std::function<double(const Trajectory&)>& score_new,
                                                const SamplerOptions& planner, std::size_t tries = 3,
                                                double margin = 0.0);

/// An experiment of the coactive loop on a dataset (docs/protocol.md).
struct EvalOptions {
  /// tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, oracle-svm, oracle-forest, manual or geometric
  std::string learner = "tpp";
  FeedbackModel feedback = FeedbackModel::kClickOneToReplaceTop;
  std::string setting = "untrained";  ///< "untrained" or "pretrained"
  /// Where feedback is given and nDCG measured (docs/protocol.md):
  /// "online" (the paper's): every test scenario is a new task on which the learner takes the
  /// user's feedback, and nDCG is that of its ranking of the same scenario after each feedback;
  /// "held-out": feedback on the task's training scenarios, nDCG on its test scenarios;
  /// "fresh-pool": every test scenario's candidates split at random (seeded) into two disjoint
  /// pools; feedback on one, nDCG on the other, which the learner never sees.
  std::string protocol = "online";
  /// Which tasks the pretrained setting pre-trains on: "all-tasks" (every task's training
  /// scenarios) or "other-tasks" (every task's but the evaluated one: leave the task out).
  /// Empty: the protocol's default, all-tasks online, other-tasks held-out and fresh-pool.
  std::string pretraining;
  /// The control of docs/protocol.md: the user's judgement of each scenario's candidates
  /// permuted at random (seeded) among them, a preference with no structure. What a learner
  /// scores with it is what memorising alone reaches.
  bool shuffle_labels = false;
  /// The features the learners see: the paper's, or the task-conditioned set (docs/features.md).
  FeatureSet features = FeatureSet::kPaper;
  /// The teaching effort is measured as the feedbacks a learning sequence (a task held-out, a
  /// test scenario online and fresh-pool) is given before its measured nDCG@1 first reaches
  /// this (t = 0 included).
  double target_ndcg1 = 0.9;
  std::size_t iterations = 20;
  std::uint64_t seed = 1;
  std::size_t seeds = 1;  ///< runs with seeds seed, seed + 1, ...; the results are averaged
  /// MMP-online's regularisation C is picked in hindsight from this grid (the paper's
  /// advantage to MMP): the C with the best mean nDCG@3.
  std::vector<double> mmp_c_grid = {0.01, 0.1, 1.0, 10.0, 100.0};
  /// Only test scenarios of this split count ("new-object", "new-environment", "new-both",
  /// "same"); empty: all. Tasks without such a scenario are left out of the averages.
  std::string test_split;
  /// The user; nullptr: the dataset's labels.
  UserModel* user = nullptr;
  /// A population prior (docs/protocol.md, *Population prior*): in the pretrained setting the
  /// pre-training loop takes these users' feedback in place of the user's own (round i on a
  /// task asks member i mod P; Oracle-svm pre-trains on their labels), so that the learner a
  /// new user meets has been taught by other people. Re-rank feedback models only. Empty:
  /// the user itself pre-trains it.
  std::vector<UserModel*> population;
  /// Experiments only: the simulated study users of the suite (the CLI gives h1, h2 on
  /// household, g1 .. g5 on grocery). The carry-over experiment's population table takes each
  /// in turn as the new user and the others as the population.
  std::vector<UserModel*> study_users;
  /// Inconsistency of the user's feedback (docs/protocol.md, *Noisy feedback*): in every round
  /// the user chooses its feedback from its judgement plus independent normal noise of this
  /// standard deviation (Likert points) per candidate, drawn afresh; nDCG, regret and alpha
  /// use the judgement itself. 0: the judgement as it is.
  double feedback_noise = 0.0;
  /// The user's indifference (Likert points, >= 0): it prefers a candidate to the top only when
  /// it judges (or, with noise, perceives) it better by more than this. With whole-number
  /// labels and no noise any margin below 1 changes nothing.
  double feedback_margin = 0.0;
  /// Planner options of waypoint corrections (waypoint count comes from the trajectories).
  /// By default only the deterministic budget (validity checks) ends a re-plan, so results
  /// do not depend on the machine's load.
  SamplerOptions correction = [] {
    SamplerOptions o;
    o.time_per_trajectory = 600.0;
    o.time_budget = 36000.0;
    return o;
  }();
  /// In the pretrained setting MMP-online retrains this many times over its pre-training loop
  /// (evenly spaced over its tasks: the other tasks, held-out, or every task once per run,
  /// online) instead of after every feedback, which would cost hours on a full suite; after
  /// pre-training it retrains after every feedback.
  std::size_t mmp_pretrain_retrains = 4;
  std::size_t threads = 0;  ///< 0: all cores (runs of different seeds and C values, and the tasks of a run, in parallel)
  /// Called after every task of every run with (finished, total); from one thread at a time.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The tasks the pretrained setting pre-trains on: options.pretraining, else the protocol's
/// default ("all-tasks" online, "other-tasks" held-out and fresh-pool).
std::string pretraining_tasks(const EvalOptions& options);

/// The theoretical reference of the paper (Theorem 1): REG_T <= 2 C |w*| / (alpha sqrt(T))
/// for alpha-informative feedback, here with estimates (docs/protocol.md).
struct RegretReference {
  double feature_bound = 0.0;   ///< C: the largest |phi| of a scaled candidate
  double w_star_norm = 0.0;     ///< |w*| of the least-squares fit of the user's scores on phi
  double w_star_r2 = 0.0;       ///< how well that linear fit explains the scores (1 = exactly linear)
  double alpha = 0.0;           ///< mean of (u(y_bar) - u(y_t)) / (u(y*) - u(y_t)) over feedbacks
  std::size_t alpha_samples = 0;
  /// The same mean over every round whose top is not the best, a round without feedback
  /// counting 0 (rounds whose feedback has no known score left out).
  double alpha_all_rounds = 0.0;
  std::size_t alpha_all_rounds_samples = 0;
  std::vector<double> curve;    ///< 2 C |w*| / (alpha sqrt(t)), t = 1 .. iterations
  /// (1/t) sum_{s <= t} xi_s, xi_s = max(0, alpha (u(y*) - u(y_s)) - (u(y_bar) - u(y_s))),
  /// averaged over the learning sequences as the regret curve; empty when a feedback's score
  /// is unknown or alpha is 0.
  std::vector<double> slack;
  std::vector<double> bound;    ///< Theorem 1 in full: curve + slack / alpha (empty with slack)
};

/// The reference as JSON: {"feature_bound", "w_star_norm", "w_star_r2", "alpha",
/// "alpha_samples", "alpha_all_rounds", "alpha_all_rounds_samples", "curve", "slack", "bound"}.
nlohmann::json regret_reference_to_json(const RegretReference& reference);

/// MMP-online's choice of C in hindsight.
struct HindsightChoice {
  std::vector<double> grid;
  std::vector<double> mean_ndcg1, mean_ndcg3;  ///< per grid value
  double picked = 0.0;
};

struct EvalResult {
  std::vector<double> ndcg1, ndcg3;  ///< mean over tasks (and seeds), one per iteration (after its feedback)
  /// nDCG before the first iteration (t = 0: the learner as it starts, untrained or pre-trained),
  /// measured and averaged as the curves.
  double initial_ndcg1 = 0.0, initial_ndcg3 = 0.0;
  /// The chance level: the expected nDCG of a uniformly random ranking of the measured
  /// scenarios, averaged as the curves.
  double chance_ndcg1 = 0.0, chance_ndcg3 = 0.0;
  /// Standard deviation over seeds of mean_ndcg1 and mean_ndcg3 (0 with one seed).
  double mean_ndcg1_std = 0.0, mean_ndcg3_std = 0.0;
  std::vector<double> ndcg1_std, ndcg3_std;  ///< standard deviation over seeds of the task means
  double mean_ndcg1 = 0.0, mean_ndcg3 = 0.0;  ///< averaged over the iterations
  std::map<std::string, std::pair<double, double>> by_category;  ///< mean nDCG@1, nDCG@3 per category
  std::map<std::string, std::pair<double, double>> initial_by_category;  ///< nDCG@1, @3 at t = 0 per category
  std::vector<double> regret;  ///< average regret REG_t of the presented top trajectories, per iteration
  std::size_t feedbacks = 0;   ///< iterations in which the user gave feedback, over all tasks and seeds
  std::size_t rounds = 0;      ///< iterations run (with or without feedback), over all tasks and seeds
  /// Teaching effort (EvalOptions::target_ndcg1), over all tasks and seeds: the learning
  /// sequences, those whose measured nDCG@1 reached the target within the iterations, and the
  /// sum over those of the feedbacks given before they first did.
  std::size_t sequences = 0, sequences_reaching_target = 0, feedbacks_to_target_sum = 0;
  std::size_t corrections_failed = 0;  ///< waypoint corrections the robot could not re-plan
  std::size_t tasks = 0;               ///< tasks in the averages
  /// The same curves restricted to the test scenarios of each split ("new-object", ...): per
  /// iteration, the mean over the tasks that have test scenarios of that split.
  struct SplitCurves {
    std::vector<double> ndcg1, ndcg3;
    double initial_ndcg1 = 0.0, initial_ndcg3 = 0.0;  ///< t = 0
    std::size_t tasks = 0;
  };
  std::map<std::string, SplitCurves> by_split;
  std::vector<std::pair<std::uint64_t, std::pair<double, double>>> per_seed;  ///< seed, mean nDCG@1, @3
  std::optional<RegretReference> regret_reference;
  std::optional<HindsightChoice> hindsight;  ///< MMP-online only
};

/// Trains `options.learner` as the online protocol's pretrained setting does: TPP and
/// MMP-online by the coactive loop on the training scenarios of every task (`iterations` rounds
/// per task, the scenarios in turn; MMP-online with C = the first value of `mmp_c_grid`),
/// Oracle-svm on every task's training labels; with the suite's scaling (returned in
/// `scaling`).
/// @pre featurize_dataset(dataset) was called
/// @throws InputError for another learner (--learner) or no iterations
std::unique_ptr<Learner> train_learner(const Dataset& dataset, const EvalOptions& options, FeatureScaling& scaling);

/// Runs the protocol (docs/protocol.md). Online: on every test scenario of every task the
/// learner starts at w = 0 (untrained) or from the coactive loop on every task's training
/// scenarios (pretrained); each iteration presents its ranking of that scenario, takes the
/// user's feedback and updates, and nDCG@1 and @3 of its new ranking of the scenario are
/// measured. Held-out: per task, the learner starts at w = 0 or from the loop on the other
/// tasks' training scenarios, iterations present the task's training scenarios in turn, and
/// nDCG is measured on the task's test scenarios.
/// @pre featurize_dataset(dataset) was called
/// @throws InputError for an unknown learner, setting, protocol, split or C grid, and for a user that
///         cannot score the dataset's candidates or answers badly
EvalResult run_evaluation(const Dataset& dataset, const EvalOptions& options);

}  // namespace coactive
