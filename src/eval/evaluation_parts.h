#pragma once
// The evaluation's parts that its source files share (not installed): a scenario prepared for
// the coactive loop, what the runs of one evaluation share, and one round's outcome.
//
// evaluation_prepare.cpp prepares the scenarios (features scaled once per suite, the user's
// judgement, fresh-pool pools, the shuffled-label control); evaluation_round.cpp runs one
// coactive round; evaluation.cpp runs the protocols, averages seeds and computes the regret
// reference.

#include "coactive/eval/evaluation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <mutex>
#include <tuple>

#include <Eigen/Cholesky>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "coactive/core/error.h"
#include "coactive/features/features.h"
#include "coactive/eval/linear_user.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/mmp.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/learning/svm_rank.h"

namespace coactive::eval_detail {

/// A scenario ready for the loop: its scaled candidates and the user's judgement of them.
struct Prepared {
  const Scenario* scenario = nullptr;
  CandidateSet set;
  std::shared_ptr<const Eigen::MatrixXd> phi;
  std::vector<double> judgement;
  double best = 0.0;
  std::size_t test_index = 0;  ///< index among the task's test scenarios (before any split filter)
  std::size_t task = 0, scenario_index = 0;  ///< where the scenario is in the dataset
  /// The user's judgement of the whole scenario, and (a fresh-pool pool) the candidates of it
  /// this one holds (empty: all), for the shuffled-label control.
  std::shared_ptr<const std::vector<double>> full_judgement;
  std::vector<std::size_t> members;
};

/// Everything the runs of one evaluation share (read-only, except the user behind its mutex).
struct Shared {
  const Dataset& dataset;
  const EvalOptions& options;
  FeatureScaling scaling;
  std::vector<std::string> feature_groups;  // FeatureInfo::group of every feature
  std::vector<std::vector<Prepared>> train, test;  // per task
  /// fresh-pool: per task, the taught pool of each test scenario (aligned with `test`, which
  /// then holds the measured pools); the pools' scenarios live in `pools`.
  std::vector<std::vector<Prepared>> taught;
  std::deque<Scenario> pools;
  std::shared_ptr<std::mutex> user_mutex;  // one for every run: the user is asked by one run at a time
  bool parallel = true;  // false: the user is not thread-safe, everything runs in turn
  /// The population prior: per population user, per task, the training scenarios (as `train`)
  /// with that user's judgement.
  std::vector<std::vector<std::vector<Prepared>>> population_train = {};
};

struct RoundOutcome {
  double regret = 0.0;
  bool feedback = false;
  bool replan_failed = false;
  std::optional<double> alpha;
  /// The same ratio over every round whose top is not the best, a round without feedback
  /// counting 0 (unknown for a correction the user cannot score).
  std::optional<double> alpha_all;
  /// Of the theorem's slack xi_t = max(0, alpha (u(y*) - u(y_t)) - (u(y_bar) - u(y_t))): the
  /// gap u(y*) - u(y_t) and the gain u(y_bar) - u(y_t) (0 without feedback; unknown for a
  /// correction the user cannot score).
  double gap = 0.0;
  std::optional<double> gain = 0.0;
};

/// The rounds of one learning sequence (a test scenario online, a task held-out) with the
/// weight its running averages have in the run's regret curve.
struct Episode {
  double weight = 1.0;
  std::vector<double> gap;
  std::vector<std::optional<double>> gain;
};


/// Every scenario of the dataset prepared for the loop, with the user's judgement (the
/// dataset's labels when `user` is null), and the fresh-pool pools (evaluation_prepare.cpp).
void prepare(Shared& shared, UserModel* user);
/// The control of one run: a copy of `base` whose judgements are permuted among each
/// scenario's candidates (evaluation_prepare.cpp).
std::unique_ptr<Shared> with_shuffled_labels(const Shared& base, std::uint64_t seed);
/// One coactive round on a scenario: rank, present the top, take the user's feedback, update
/// (evaluation_round.cpp).
RoundOutcome coactive_round(Learner& learner, const Prepared& p, Shared& shared, std::uint64_t seed, Rng& rng);

}  // namespace coactive::eval_detail
