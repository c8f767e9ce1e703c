// The evaluation (docs/protocol.md): the online, held-out and fresh-pool protocols, pre-training,
// seeds averaged, the regret reference of Theorem 1, training a learner on a dataset.
#include "evaluation_parts.h"

namespace coactive {

std::string pretraining_tasks(const EvalOptions& options) {
  if (!options.pretraining.empty()) return options.pretraining;
  return options.protocol == "online" ? "all-tasks" : "other-tasks";
}

using namespace eval_detail;

namespace {

void check_learner_name(const std::string& name) {
  if (!trained_on_labels(name)) make_learner(name, LearnerSettings{1.0, {"g"}});
}


/// The outcome of one run (one seed, one learner configuration).
struct Run {
  EvalResult result;
  double alpha_sum = 0.0, alpha_all_sum = 0.0;
  std::size_t alpha_samples = 0, alpha_all_samples = 0;
  std::vector<Episode> episodes;  ///< weights sum to 1 over the run (or over the averaged runs)
};

/// The curves of one task: per iteration, nDCG@1 and @3 averaged over its test scenarios,
/// the same per split, the running average regret, the t = 0 point and the chance level.
struct TaskCurves {
  std::vector<double> ndcg1, ndcg3, regret;
  double initial1 = 0.0, initial3 = 0.0, chance1 = 0.0, chance3 = 0.0;
  std::map<std::string, std::tuple<std::vector<double>, std::vector<double>, std::size_t>> by_split;
  std::map<std::string, std::pair<double, double>> initial_by_split;  ///< sums of nDCG@1, @3 at t = 0
  std::size_t feedbacks = 0, corrections_failed = 0, rounds = 0;
  /// Learning sequences, those whose measured nDCG@1 reached the target, and the feedbacks
  /// they had been given when they first did.
  std::size_t sequences = 0, reached = 0, feedbacks_to_target = 0;
  double alpha_sum = 0.0, alpha_all_sum = 0.0;
  std::size_t alpha_samples = 0, alpha_all_samples = 0;
  std::vector<Episode> episodes;
};

/// A fresh learner for task t (Oracle-svm is trained on the task's training labels, and in
/// the pretrained setting on every task's, or every other task's when the setting leaves the
/// task out; it never learns from feedback).
std::unique_ptr<Learner> fresh_learner(const Shared& shared, std::size_t t, double c) {
  const EvalOptions& options = shared.options;
  if (trained_on_labels(options.learner)) {
    const bool pretrained = options.setting == "pretrained";
    const bool leave_out = pretrained && pretraining_tasks(options) == "other-tasks";
    std::vector<LabelledSet> labelled;
    // Pre-trained with a population prior: the population's labels in place of the user's.
    const bool population = pretrained && !shared.population_train.empty();
    for (std::size_t other = 0; other < shared.dataset.tasks.size(); ++other)
      if (pretrained ? !(leave_out && other == t) : other == t) {
        if (!population)
          for (const Prepared& s : shared.train[other]) labelled.push_back({*s.phi, s.judgement});
        for (const auto& member : shared.population_train)
          for (const Prepared& s : member[other]) labelled.push_back({*s.phi, s.judgement});
      }
    return train_on_labels(options.learner, labelled);
  }
  return make_learner(options.learner, LearnerSettings{c, shared.feature_groups});
}

/// The pre-training loop: `iterations` coactive rounds on the training scenarios (in turn) of
/// every task but `excluded` (none when it is out of range), in task order.
void pretrain_loop(Learner& learner, Shared& shared, std::uint64_t seed, std::size_t excluded, Rng& rng) {
  const EvalOptions& options = shared.options;
  const std::size_t tasks = shared.dataset.tasks.size();
  const std::size_t blocks = excluded < tasks ? tasks - 1 : tasks;
  const std::size_t retrains = std::max<std::size_t>(1, options.mmp_pretrain_retrains);
  auto* mmp = dynamic_cast<MaxMarginPlanning*>(&learner);
  if (mmp) mmp->set_deferred(true);
  std::size_t block = 0;
  for (std::size_t other = 0; other < tasks; ++other) {
    if (other == excluded) continue;
    for (std::size_t i = 0; i < options.iterations; ++i) {
      // With a population prior, round i asks population member i mod P instead of the user.
      const auto& source = shared.population_train.empty()
                               ? shared.train[other]
                               : shared.population_train[i % shared.population_train.size()][other];
      coactive_round(learner, source[i % source.size()], shared, derive_seed(derive_seed(seed ^ 0x9a11ULL, other), i), rng);
    }
    ++block;
    // MMP-online retrains at `retrains` evenly spaced points of the loop.
    if (mmp && (block * retrains / blocks != (block - 1) * retrains / blocks || block == blocks)) {
      mmp->set_deferred(false);
      if (block < blocks) mmp->set_deferred(true);
    }
  }
  if (mmp) mmp->set_deferred(false);
}

/// The learner task t starts from: fresh (untrained), or pre-trained by the loop on the other
/// tasks (`rng` continues through it). Oracle-svm is trained, never pre-trained by the loop.
std::unique_ptr<Learner> task_start(Shared& shared, std::size_t t, std::uint64_t seed, double c, Rng& rng) {
  std::unique_ptr<Learner> learner = fresh_learner(shared, t, c);
  if (shared.options.setting == "pretrained" && !trained_on_labels(shared.options.learner))
    pretrain_loop(*learner, shared, seed, pretraining_tasks(shared.options) == "other-tasks" ? t : shared.dataset.tasks.size(), rng);
  return learner;
}

void add_round(TaskCurves& curves, const RoundOutcome& round) {
  curves.episodes.back().gap.push_back(round.gap);
  curves.episodes.back().gain.push_back(round.gain);
  curves.feedbacks += round.feedback ? 1 : 0;
  curves.corrections_failed += round.replan_failed ? 1 : 0;
  ++curves.rounds;
  if (round.alpha_all) {
    curves.alpha_all_sum += *round.alpha_all;
    ++curves.alpha_all_samples;
  }
  if (round.alpha) {
    curves.alpha_sum += *round.alpha;
    ++curves.alpha_samples;
  }
}

TaskCurves empty_curves(std::size_t T) {
  TaskCurves curves;
  curves.ndcg1.assign(T, 0.0);
  curves.ndcg3.assign(T, 0.0);
  curves.regret.assign(T, 0.0);
  return curves;
}

/// Adds the nDCG of the learner's ranking of scenario s after iteration i, weighted by
/// 1 / `scenarios`, to the curves (and, unweighted, to its split's); returns its nDCG@1.
double measure(TaskCurves& curves, const Learner& learner, const Prepared& s, std::uint64_t tie_seed, std::size_t i,
               std::size_t T, double scenarios) {
  const auto order = rank_by_score(learner.score(s.set), tie_seed);
  const double a = ndcg_at_k(order, s.judgement, 1), b = ndcg_at_k(order, s.judgement, 3);
  curves.ndcg1[i] += a / scenarios;
  curves.ndcg3[i] += b / scenarios;
  auto& [c1, c3, count] = curves.by_split[s.scenario->split];
  if (c1.empty()) c1.assign(T, 0.0), c3.assign(T, 0.0);
  c1[i] += a;
  c3[i] += b;
  if (i == 0) ++count;
  return a;
}

/// The t = 0 point and the chance level of scenario s, weighted by 1 / `scenarios`; returns
/// its nDCG@1.
double measure_start(TaskCurves& curves, const Learner& learner, const Prepared& s, std::uint64_t tie_seed,
                     double scenarios) {
  const auto order = rank_by_score(learner.score(s.set), tie_seed);
  const double a = ndcg_at_k(order, s.judgement, 1);
  auto& [split1, split3] = curves.initial_by_split[s.scenario->split];
  split1 += a;
  split3 += ndcg_at_k(order, s.judgement, 3);
  curves.initial1 += a / scenarios;
  curves.initial3 += ndcg_at_k(order, s.judgement, 3) / scenarios;
  curves.chance1 += expected_random_ndcg(s.judgement, 1) / scenarios;
  curves.chance3 += expected_random_ndcg(s.judgement, 3) / scenarios;
  return a;
}

/// Follows one learning sequence towards the target nDCG@1: `ndcg1` is its measured nDCG@1
/// (over its measured scenarios) after `feedbacks` feedbacks.
struct TargetTracker {
  double target;
  bool reached = false;
  void observe(TaskCurves& curves, double ndcg1, std::size_t feedbacks) {
    if (reached || !(ndcg1 >= target - 1e-12)) return;
    reached = true;
    ++curves.reached;
    curves.feedbacks_to_target += feedbacks;
  }
};

/// Held-out protocol for task t: feedback on its training scenarios, nDCG on its test ones; the
/// learner is a copy of `pretrained` when given (pre-trained on every task), else the task's own
/// start.
TaskCurves held_out_task(Shared& shared, std::size_t t, std::uint64_t seed, double c, const Learner* pretrained) {
  const EvalOptions& options = shared.options;
  const std::size_t T = options.iterations;
  TaskCurves curves = empty_curves(T);
  Rng rng(derive_seed(seed, t));
  std::unique_ptr<Learner> learner = pretrained ? pretrained->clone() : task_start(shared, t, seed, c, rng);
  double regret_sum = 0.0;
  const auto scenarios = static_cast<double>(shared.test[t].size());
  TargetTracker target{options.target_ndcg1};
  double start = 0.0;
  for (const Prepared& s : shared.test[t])
    start += measure_start(curves, *learner, s, derive_seed(derive_seed(seed ^ 0x1417ULL, t), s.test_index), scenarios) / scenarios;
  ++curves.sequences;
  target.observe(curves, start, 0);
  curves.episodes.push_back({1.0, {}, {}});
  for (std::size_t i = 0; i < T; ++i) {
    const RoundOutcome round = coactive_round(*learner, shared.train[t][i % shared.train[t].size()], shared,
                                              derive_seed(derive_seed(seed ^ 0x5eedULL, t), i), rng);
    add_round(curves, round);
    regret_sum += round.regret;
    curves.regret[i] = regret_sum / static_cast<double>(i + 1);
    double now = 0.0;
    for (const Prepared& s : shared.test[t])
      now += measure(curves, *learner, s, derive_seed(derive_seed(seed, t), i), i, T, scenarios) / scenarios;
    target.observe(curves, now, curves.feedbacks);
  }
  return curves;
}

/// Online protocol for task t: each test scenario is a new task; the learner (a copy of
/// `pretrained` when given, else of the task's own start: fresh, or pre-trained without the
/// task) learns on it from the user's feedback, and nDCG is measured on it. fresh-pool: the
/// same, but the feedback is on the scenario's taught pool and nDCG on its measured pool.
TaskCurves online_task(Shared& shared, std::size_t t, std::uint64_t seed, double c, const Learner* pretrained) {
  const EvalOptions& options = shared.options;
  const std::size_t T = options.iterations;
  const bool pools = options.protocol == "fresh-pool";
  TaskCurves curves = empty_curves(T);
  const auto scenarios = static_cast<double>(shared.test[t].size());
  std::unique_ptr<Learner> own;
  if (!pretrained) {  // Oracle-svm: trained once per task; leave-the-task-out: pre-trained once per task
    Rng rng(derive_seed(seed ^ 0x9a11ULL, t));
    own = task_start(shared, t, seed, c, rng);
  }
  const Learner& start = pretrained ? *pretrained : *own;
  for (std::size_t j = 0; j < shared.test[t].size(); ++j) {
    const Prepared& measured = shared.test[t][j];
    const Prepared& presented = pools ? shared.taught[t][j] : measured;
    const std::uint64_t episode = derive_seed(derive_seed(seed, t), measured.test_index);
    Rng rng(episode);
    std::unique_ptr<Learner> learner = start.clone();
    TargetTracker target{options.target_ndcg1};
    const std::size_t feedbacks_before = curves.feedbacks;
    ++curves.sequences;
    target.observe(curves, measure_start(curves, *learner, measured, derive_seed(episode ^ 0x1417ULL, 0), scenarios), 0);
    double regret_sum = 0.0;
    curves.episodes.push_back({1.0 / scenarios, {}, {}});
    for (std::size_t i = 0; i < T; ++i) {
      const RoundOutcome round =
          coactive_round(*learner, presented, shared, derive_seed(episode ^ 0x5eedULL, i), rng);
      add_round(curves, round);
      regret_sum += round.regret;
      curves.regret[i] += regret_sum / static_cast<double>(i + 1) / scenarios;
      target.observe(curves, measure(curves, *learner, measured, derive_seed(episode, i), i, T, scenarios),
                     curves.feedbacks - feedbacks_before);
    }
  }
  return curves;
}

/// Adds one task's per-split curves (each the mean over the task's test scenarios of that
/// split) to the run's sums over tasks.
void add_split_curves(std::map<std::string, EvalResult::SplitCurves>& sums, const TaskCurves& curves, std::size_t T) {
  for (const auto& [split, task_sums] : curves.by_split) {
    const auto& [c1, c3, count] = task_sums;
    auto& split_curves = sums[split];
    if (split_curves.ndcg1.empty()) split_curves.ndcg1.assign(T, 0.0), split_curves.ndcg3.assign(T, 0.0);
    for (std::size_t i = 0; i < T; ++i) {
      split_curves.ndcg1[i] += c1[i] / static_cast<double>(count);
      split_curves.ndcg3[i] += c3[i] / static_cast<double>(count);
    }
    if (const auto start = curves.initial_by_split.find(split); start != curves.initial_by_split.end()) {
      split_curves.initial_ndcg1 += start->second.first / static_cast<double>(count);
      split_curves.initial_ndcg3 += start->second.second / static_cast<double>(count);
    }
    ++split_curves.tasks;
  }
}

/// The per-split sums over tasks as means over the tasks that have the split.
EvalResult::SplitCurves split_means(EvalResult::SplitCurves curves) {
  const auto tasks = static_cast<double>(curves.tasks);
  for (std::size_t i = 0; i < curves.ndcg1.size(); ++i) {
    curves.ndcg1[i] /= tasks;
    curves.ndcg3[i] /= tasks;
  }
  curves.initial_ndcg1 /= tasks;
  curves.initial_ndcg3 /= tasks;
  return curves;
}

Run run_single(Shared& shared, std::uint64_t seed, double c, const std::function<void()>& task_done) {
  const Dataset& dataset = shared.dataset;
  const EvalOptions& options = shared.options;
  const std::size_t T = options.iterations;
  Run run;
  EvalResult& result = run.result;
  result.ndcg1.assign(T, 0.0);
  result.ndcg3.assign(T, 0.0);
  result.regret.assign(T, 0.0);
  std::map<std::string, std::pair<double, double>> category_sum, initial_sum;
  std::map<std::string, std::size_t> category_count;
  std::map<std::string, EvalResult::SplitCurves> split_task_sums;
  std::size_t active = 0;
  for (const auto& test : shared.test) active += test.empty() ? 0 : 1;
  result.tasks = active;
  const auto tasks = static_cast<double>(active);
  const bool held_out = options.protocol == "held-out";
  // Pretrained on all tasks: one pre-training on every task's training scenarios (Oracle-svm:
  // one training on every task's labels), copied for every task (held-out) or test scenario
  // (online, fresh-pool). Leaving the task out pre-trains once per task instead.
  std::unique_ptr<Learner> pretrained;
  if (options.setting == "pretrained" && pretraining_tasks(options) == "all-tasks") {
    pretrained = fresh_learner(shared, dataset.tasks.size(), c);
    if (!trained_on_labels(options.learner)) {
      Rng rng(derive_seed(seed ^ 0x9a11ULL, dataset.tasks.size()));
      pretrain_loop(*pretrained, shared, seed, dataset.tasks.size(), rng);
    }
  }
  // Tasks are independent: computed in parallel, added up in task order (the same bytes
  // whatever the thread count).
  std::vector<TaskCurves> per_task(dataset.tasks.size());
  auto one_task = [&](std::size_t t) {
    if (!shared.test[t].empty())
      per_task[t] = held_out ? held_out_task(shared, t, seed, c, pretrained.get()) : online_task(shared, t, seed, c, pretrained.get());
    if (task_done) task_done();
  };
  if (shared.parallel)
    tbb::parallel_for(std::size_t{0}, dataset.tasks.size(), one_task);
  else
    for (std::size_t t = 0; t < dataset.tasks.size(); ++t) one_task(t);
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    if (shared.test[t].empty()) continue;
    const TaskCurves& curves = per_task[t];
    result.feedbacks += curves.feedbacks;
    result.rounds += curves.rounds;
    result.sequences += curves.sequences;
    result.sequences_reaching_target += curves.reached;
    result.feedbacks_to_target_sum += curves.feedbacks_to_target;
    result.corrections_failed += curves.corrections_failed;
    result.initial_ndcg1 += curves.initial1 / tasks;
    result.initial_ndcg3 += curves.initial3 / tasks;
    result.chance_ndcg1 += curves.chance1 / tasks;
    result.chance_ndcg3 += curves.chance3 / tasks;
    run.alpha_sum += curves.alpha_sum;
    run.alpha_samples += curves.alpha_samples;
    run.alpha_all_sum += curves.alpha_all_sum;
    run.alpha_all_samples += curves.alpha_all_samples;
    for (Episode episode : curves.episodes) {
      episode.weight /= tasks;
      run.episodes.push_back(std::move(episode));
    }
    double n1_sum = 0.0, n3_sum = 0.0;
    for (std::size_t i = 0; i < T; ++i) {
      result.ndcg1[i] += curves.ndcg1[i] / tasks;
      result.ndcg3[i] += curves.ndcg3[i] / tasks;
      result.regret[i] += curves.regret[i] / tasks;
      n1_sum += curves.ndcg1[i];
      n3_sum += curves.ndcg3[i];
    }
    add_split_curves(split_task_sums, curves, T);
    const std::string& category = dataset.tasks[t].category;
    auto& sum = category_sum[category];
    sum.first += n1_sum / static_cast<double>(T);
    sum.second += n3_sum / static_cast<double>(T);
    initial_sum[category].first += curves.initial1;
    initial_sum[category].second += curves.initial3;
    ++category_count[category];
  }
  for (std::size_t i = 0; i < T; ++i) {
    result.mean_ndcg1 += result.ndcg1[i] / static_cast<double>(T);
    result.mean_ndcg3 += result.ndcg3[i] / static_cast<double>(T);
  }
  for (const auto& [category, sum] : category_sum) {
    const auto count = static_cast<double>(category_count[category]);
    result.by_category[category] = {sum.first / count, sum.second / count};
    result.initial_by_category[category] = {initial_sum[category].first / count, initial_sum[category].second / count};
  }
  for (auto& [split, curves] : split_task_sums) result.by_split[split] = split_means(curves);
  result.per_seed.push_back({seed, {result.mean_ndcg1, result.mean_ndcg3}});
  return run;
}

/// The mean of runs over seeds, with the spread of the per-iteration nDCG.
Run average(const std::vector<Run>& runs) {
  Run out;
  EvalResult& r = out.result;
  const std::size_t T = runs.front().result.ndcg1.size();
  const auto n = static_cast<double>(runs.size());
  r.ndcg1.assign(T, 0.0);
  r.ndcg3.assign(T, 0.0);
  r.regret.assign(T, 0.0);
  r.ndcg1_std.assign(T, 0.0);
  r.ndcg3_std.assign(T, 0.0);
  for (const Run& run : runs) {
    const EvalResult& x = run.result;
    for (std::size_t i = 0; i < T; ++i) {
      r.ndcg1[i] += x.ndcg1[i] / n;
      r.ndcg3[i] += x.ndcg3[i] / n;
      r.regret[i] += x.regret[i] / n;
    }
    r.mean_ndcg1 += x.mean_ndcg1 / n;
    r.mean_ndcg3 += x.mean_ndcg3 / n;
    r.initial_ndcg1 += x.initial_ndcg1 / n;
    r.initial_ndcg3 += x.initial_ndcg3 / n;
    r.chance_ndcg1 += x.chance_ndcg1 / n;
    r.chance_ndcg3 += x.chance_ndcg3 / n;
    for (const auto& [category, means] : x.by_category) {
      r.by_category[category].first += means.first / n;
      r.by_category[category].second += means.second / n;
    }
    for (const auto& [category, means] : x.initial_by_category) {
      r.initial_by_category[category].first += means.first / n;
      r.initial_by_category[category].second += means.second / n;
    }
    r.feedbacks += x.feedbacks;
    r.rounds += x.rounds;
    r.sequences += x.sequences;
    r.sequences_reaching_target += x.sequences_reaching_target;
    r.feedbacks_to_target_sum += x.feedbacks_to_target_sum;
    r.tasks = x.tasks;
    for (const auto& [split, curves] : x.by_split) {
      auto& mean = r.by_split[split];
      if (mean.ndcg1.empty()) mean.ndcg1.assign(T, 0.0), mean.ndcg3.assign(T, 0.0);
      mean.tasks = curves.tasks;
      for (std::size_t i = 0; i < T; ++i) {
        mean.ndcg1[i] += curves.ndcg1[i] / n;
        mean.ndcg3[i] += curves.ndcg3[i] / n;
      }
      mean.initial_ndcg1 += curves.initial_ndcg1 / n;
      mean.initial_ndcg3 += curves.initial_ndcg3 / n;
    }
    r.corrections_failed += x.corrections_failed;
    r.per_seed.insert(r.per_seed.end(), x.per_seed.begin(), x.per_seed.end());
    out.alpha_sum += run.alpha_sum;
    out.alpha_samples += run.alpha_samples;
    out.alpha_all_sum += run.alpha_all_sum;
    out.alpha_all_samples += run.alpha_all_samples;
    for (Episode episode : run.episodes) {
      episode.weight /= n;
      out.episodes.push_back(std::move(episode));
    }
  }
  if (runs.size() > 1)
    for (const Run& run : runs) {
      for (std::size_t i = 0; i < T; ++i) {
        r.ndcg1_std[i] += std::pow(run.result.ndcg1[i] - r.ndcg1[i], 2) / (n - 1);
        r.ndcg3_std[i] += std::pow(run.result.ndcg3[i] - r.ndcg3[i], 2) / (n - 1);
      }
      r.mean_ndcg1_std += std::pow(run.result.mean_ndcg1 - r.mean_ndcg1, 2) / (n - 1);
      r.mean_ndcg3_std += std::pow(run.result.mean_ndcg3 - r.mean_ndcg3, 2) / (n - 1);
    }
  for (std::size_t i = 0; i < T; ++i) {
    r.ndcg1_std[i] = std::sqrt(r.ndcg1_std[i]);
    r.ndcg3_std[i] = std::sqrt(r.ndcg3_std[i]);
  }
  r.mean_ndcg1_std = std::sqrt(r.mean_ndcg1_std);
  r.mean_ndcg3_std = std::sqrt(r.mean_ndcg3_std);
  return out;
}

/// C, |w*| and its fit for the regret reference: w* is the least-squares fit (tiny ridge) of
/// the user's scores on the scaled features, both centred per scenario (only differences
/// within a context matter to a ranking).
RegretReference regret_reference(const Shared& shared, const Run& run, std::size_t iterations) {
  RegretReference ref;
  const auto dims = static_cast<Eigen::Index>(shared.scaling.names.size());
  std::vector<std::pair<const Eigen::MatrixXd*, const std::vector<double>*>> contexts;
  for (const auto* group : {&shared.train, &shared.test})
    for (const auto& task : *group)
      for (const Prepared& p : task) {
        ref.feature_bound = std::max(ref.feature_bound, p.phi->rowwise().norm().maxCoeff());
        contexts.emplace_back(p.phi.get(), &p.judgement);
      }
  const CentredFit fit = fit_centred(contexts, dims);
  const Eigen::VectorXd& w = fit.w;
  ref.w_star_norm = w.norm();
  ref.w_star_r2 = fit.r2;
  ref.alpha_all_rounds_samples = run.alpha_all_samples;
  ref.alpha_all_rounds = run.alpha_all_samples > 0 ? run.alpha_all_sum / static_cast<double>(run.alpha_all_samples) : 0.0;
  ref.alpha_samples = run.alpha_samples;
  ref.alpha = run.alpha_samples > 0 ? run.alpha_sum / static_cast<double>(run.alpha_samples) : 0.0;
  if (!(ref.alpha > 0.0)) return ref;
  for (std::size_t t = 1; t <= iterations; ++t)
    ref.curve.push_back(2.0 * ref.feature_bound * ref.w_star_norm / (ref.alpha * std::sqrt(static_cast<double>(t))));
  // The slack term, averaged as the regret curve is: per sequence (1/T) sum_t xi_t with the
  // estimated alpha, weighted. Unknown when a feedback's score is (a correction the labels
  // cannot score).
  for (const Episode& episode : run.episodes)
    for (const auto& gain : episode.gain)
      if (!gain) return ref;
  ref.slack.assign(iterations, 0.0);
  for (const Episode& episode : run.episodes) {
    double sum = 0.0;
    for (std::size_t i = 0; i < episode.gap.size() && i < iterations; ++i) {
      sum += std::max(0.0, ref.alpha * episode.gap[i] - *episode.gain[i]);
      ref.slack[i] += episode.weight * sum / static_cast<double>(i + 1);
    }
  }
  for (std::size_t i = 0; i < iterations; ++i) ref.bound.push_back(ref.curve[i] + ref.slack[i] / ref.alpha);
  return ref;
}

void check_options(const Dataset& dataset, const EvalOptions& options) {
  if (options.setting != "untrained" && options.setting != "pretrained")
    throw InputError("", "--setting", "expected untrained or pretrained, got '" + options.setting + "'");
  if (options.protocol != "online" && options.protocol != "held-out" && options.protocol != "fresh-pool")
    throw InputError("", "--protocol", "expected online, held-out or fresh-pool, got '" + options.protocol + "'");
  if (!options.pretraining.empty() && options.pretraining != "all-tasks" && options.pretraining != "other-tasks")
    throw InputError("", "--pretrain-on", "expected all-tasks or other-tasks, got '" + options.pretraining + "'");
  if (options.shuffle_labels && options.user && options.user->scores_new_trajectories() &&
      (options.feedback == FeedbackModel::kWaypointCorrection || options.feedback == FeedbackModel::kMixed))
    throw InputError("", "--shuffle-labels",
                     "a scoring user judges re-planned corrections by its own score, which shuffled labels do not have "
                     "(use re-rank feedback or the dataset's labels)");
  if (options.iterations == 0) throw InputError("", "--iterations", "must be at least 1");
  if (options.seeds == 0) throw InputError("", "--seeds", "must be at least 1");
  if (!(options.feedback_noise >= 0.0) || !std::isfinite(options.feedback_noise))
    throw InputError("", "--feedback-noise", "must be a finite number >= 0");
  if (!(options.feedback_margin >= 0.0) || !std::isfinite(options.feedback_margin))
    throw InputError("", "--feedback-margin", "must be a finite number >= 0");
  if (!(options.target_ndcg1 >= 0.0 && options.target_ndcg1 <= 1.0))
    throw InputError("", "--target-ndcg1", "must be a number from 0 to 1");
  check_learner_name(options.learner);
  if (options.learner == "mmp-online") {
    if (options.mmp_c_grid.empty()) throw InputError("", "--mmp-c", "the grid of C values is empty");
    for (const double c : options.mmp_c_grid)
      if (!(c > 0.0) || !std::isfinite(c)) throw InputError("", "--mmp-c", "every C must be a positive number");
  }
  if (!options.population.empty()) {
    if (options.setting != "pretrained")
      throw InputError("", "--population", "a population pre-trains the learner: use it with --setting pretrained");
    if (options.feedback == FeedbackModel::kWaypointCorrection || options.feedback == FeedbackModel::kMixed)
      throw InputError("", "--population",
                       "the population's feedback is re-rank feedback on the candidates: use a re-rank feedback model");
    for (const UserModel* member : options.population)
      if (!member) throw InputError("", "--population", "a member of the population is missing");
  }
  if (options.setting == "pretrained" && dataset.tasks.size() < 2)
    throw InputError(dataset.directory.string(), "tasks", "the pretrained setting needs at least two tasks");
}

}  // namespace

std::unique_ptr<Learner> train_learner(const Dataset& dataset, const EvalOptions& options, FeatureScaling& scaling) {
  if (options.iterations == 0) throw InputError("", "--iterations", "must be at least 1");
  const auto& learners = feedback_learner_names();
  if (!trained_on_labels(options.learner) && std::find(learners.begin(), learners.end(), options.learner) == learners.end())
    throw InputError("", "--learner",
                     "expected tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, oracle-svm or oracle-forest (the "
                     "learners with a "
                     "model), got '" + options.learner + "'");
  EvalOptions pretrained = options;
  pretrained.setting = "pretrained";
  pretrained.pretraining = "all-tasks";
  Shared shared{dataset, pretrained, {}, {}, {}, {}, {}, {}, std::make_shared<std::mutex>()};
  prepare(shared, options.user);
  scaling = shared.scaling;
  const std::size_t none = dataset.tasks.size();  // no task left out
  std::unique_ptr<Learner> learner = fresh_learner(shared, none, options.mmp_c_grid.empty() ? 1.0 : options.mmp_c_grid.front());
  if (!trained_on_labels(options.learner)) {
    Rng rng(derive_seed(options.seed ^ 0x9a11ULL, none));
    pretrain_loop(*learner, shared, options.seed, none, rng);
  }
  return learner;
}

nlohmann::json regret_reference_to_json(const RegretReference& reference) {
  return {{"feature_bound", reference.feature_bound},
          {"w_star_norm", reference.w_star_norm},
          {"w_star_r2", reference.w_star_r2},
          {"alpha", reference.alpha},
          {"alpha_samples", reference.alpha_samples},
          {"alpha_all_rounds", reference.alpha_all_rounds},
          {"alpha_all_rounds_samples", reference.alpha_all_rounds_samples},
          {"curve", reference.curve},
          {"slack", reference.slack},
          {"bound", reference.bound}};
}

EvalResult run_evaluation(const Dataset& dataset, const EvalOptions& options) {
  check_options(dataset, options);
  Shared shared{dataset, options, {}, {}, {}, {}, {}, {}, std::make_shared<std::mutex>()};
  prepare(shared, options.user);
  if (std::all_of(shared.test.begin(), shared.test.end(), [](const auto& test) { return test.empty(); }))
    throw InputError(dataset.directory.string(), "--split", "no test scenario has the split '" + options.test_split + "'");

  const std::vector<double> grid = options.learner == "mmp-online" ? options.mmp_c_grid : std::vector<double>{1.0};
  const std::size_t jobs = grid.size() * options.seeds;
  std::vector<Run> runs(jobs);
  std::mutex progress_mutex;
  std::size_t finished = 0;
  const std::size_t total = jobs * dataset.tasks.size();
  const std::function<void()> task_done = [&] {
    std::lock_guard lock(progress_mutex);
    ++finished;
    if (options.progress) options.progress(finished, total);
  };
  const bool parallel = !options.user || options.user->thread_safe();
  shared.parallel = parallel;
  // The control draws its permutation afresh for every seed.
  std::vector<std::unique_ptr<Shared>> shuffled;
  if (options.shuffle_labels)
    for (std::size_t k = 0; k < options.seeds; ++k) shuffled.push_back(with_shuffled_labels(shared, options.seed + k));
  auto shared_of = [&](std::size_t seed_index) -> Shared& { return shuffled.empty() ? shared : *shuffled[seed_index]; };
  auto job = [&](std::size_t k) {
    runs[k] = run_single(shared_of(k % options.seeds), options.seed + k % options.seeds, grid[k / options.seeds], task_done);
  };
  if (parallel) {
    const std::size_t threads =
        options.threads > 0 ? options.threads : static_cast<std::size_t>(tbb::info::default_concurrency());
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, jobs, job); });
  } else {
    for (std::size_t k = 0; k < jobs; ++k) job(k);
  }

  std::vector<Run> per_c;
  for (std::size_t g = 0; g < grid.size(); ++g)
    per_c.push_back(average(std::vector<Run>(runs.begin() + static_cast<std::ptrdiff_t>(g * options.seeds),
                                             runs.begin() + static_cast<std::ptrdiff_t>((g + 1) * options.seeds))));
  std::size_t picked = 0;
  for (std::size_t g = 1; g < grid.size(); ++g)
    if (per_c[g].result.mean_ndcg3 > per_c[picked].result.mean_ndcg3) picked = g;
  EvalResult result = per_c[picked].result;
  if (options.learner == "mmp-online") {
    HindsightChoice choice;
    choice.grid = grid;
    for (const Run& run : per_c) {
      choice.mean_ndcg1.push_back(run.result.mean_ndcg1);
      choice.mean_ndcg3.push_back(run.result.mean_ndcg3);
    }
    choice.picked = grid[picked];
    result.hindsight = choice;
  }
  result.regret_reference = regret_reference(shared_of(0), per_c[picked], options.iterations);
  return result;
}

}  // namespace coactive
