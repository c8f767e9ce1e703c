// Scenarios prepared for the coactive loop (docs/protocol.md): features scaled once per suite,
// the user's judgement of every candidate, the fresh-pool pools, and the shuffled-label control.
#include "evaluation_parts.h"

namespace coactive::eval_detail {

namespace {


/// The candidates `members` of a scenario as a scenario of their own (same scene and world).
Scenario pool_of(const Scenario& scenario, const std::vector<std::size_t>& members, const std::string& suffix) {
  Scenario pool;
  pool.id = scenario.id + suffix;
  pool.role = scenario.role;
  pool.environment = scenario.environment;
  pool.object = scenario.object;
  pool.split = scenario.split;
  pool.scene = scenario.scene;
  pool.robot = scenario.robot;
  pool.world = scenario.world;
  pool.raw_features.resize(static_cast<Eigen::Index>(members.size()), scenario.raw_features.cols());
  for (std::size_t i = 0; i < members.size(); ++i) {
    pool.trajectories.push_back(scenario.trajectories[members[i]]);
    pool.labels.push_back(scenario.labels[members[i]]);
    pool.raw_features.row(static_cast<Eigen::Index>(i)) = scenario.raw_features.row(static_cast<Eigen::Index>(members[i]));
  }
  return pool;
}

/// One scaling for the suite, fitted on the candidates (`rows`, per task and scenario) of every
/// training scenario.
FeatureScaling suite_scaling(const Dataset& dataset, const std::vector<std::vector<Eigen::MatrixXd>>& rows, FeatureSet set) {
  const std::vector<std::string> names = feature_names(dataset.vocabulary, set);
  Eigen::Index count = 0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t)
    for (std::size_t k = 0; k < dataset.tasks[t].scenarios.size(); ++k)
      if (dataset.tasks[t].scenarios[k].role == "train") count += rows[t][k].rows();
  Eigen::MatrixXd fitting(count, static_cast<Eigen::Index>(names.size()));
  count = 0;
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t)
    for (std::size_t k = 0; k < dataset.tasks[t].scenarios.size(); ++k)
      if (dataset.tasks[t].scenarios[k].role == "train") {
        fitting.middleRows(count, rows[t][k].rows()) = rows[t][k];
        count += rows[t][k].rows();
      }
  return FeatureScaling::fit(fitting, names);
}

Prepared prepared_of(const Scenario& s, const Eigen::MatrixXd& rows, const std::string& context,
                     const FeatureScaling& scaling, std::vector<double> judgement) {
  Prepared p;
  p.scenario = &s;
  auto phi = std::make_shared<const Eigen::MatrixXd>(scaling.apply_rows(rows));
  p.set = CandidateSet{context, *phi, &s.trajectories, &s.scene, s.world.get()};
  p.phi = std::move(phi);
  p.judgement = std::move(judgement);
  p.best = *std::max_element(p.judgement.begin(), p.judgement.end());
  return p;
}

}  // namespace

void prepare(Shared& shared, UserModel* user) {
  const Dataset& dataset = shared.dataset;
  const EvalOptions& options = shared.options;
  // The candidates' features in the chosen set, per task and scenario.
  std::vector<std::vector<Eigen::MatrixXd>> rows(dataset.tasks.size());
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t)
    for (const Scenario& s : dataset.tasks[t].scenarios)
      rows[t].push_back(extend_features(s.raw_features, s.scene, s.trajectories, options.features));
  shared.scaling = suite_scaling(dataset, rows, options.features);
  shared.feature_groups.clear();
  for (const FeatureInfo& f : feature_table(dataset.vocabulary, options.features)) shared.feature_groups.push_back(f.group);
  shared.train.assign(dataset.tasks.size(), {});
  shared.test.assign(dataset.tasks.size(), {});
  shared.taught.assign(dataset.tasks.size(), {});
  shared.pools.clear();
  for (std::size_t t = 0; t < dataset.tasks.size(); ++t) {
    std::size_t tests = 0;
    const std::vector<Scenario>& scenarios = dataset.tasks[t].scenarios;
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      const Scenario& s = scenarios[k];
      std::vector<double> judgement = user ? user->score(s, s.trajectories) : s.labels;
      const auto full = std::make_shared<const std::vector<double>>(judgement);
      auto locate = [&](Prepared& p) {
        p.task = t;
        p.scenario_index = k;
        p.full_judgement = full;
      };
      const std::size_t test_index = s.role == "test" ? tests++ : 0;
      if (s.role == "test" && !options.test_split.empty() && s.split != options.test_split) continue;
      const std::string context = dataset.tasks[t].id + "/" + s.id;
      if (s.role == "train") {
        shared.train[t].push_back(prepared_of(s, rows[t][k], context, shared.scaling, std::move(judgement)));
        locate(shared.train[t].back());
        continue;
      }
      if (options.protocol != "fresh-pool" || s.trajectories.size() < 2) {
        shared.test[t].push_back(prepared_of(s, rows[t][k], context, shared.scaling, std::move(judgement)));
        shared.test[t].back().test_index = test_index;
        locate(shared.test[t].back());
        if (options.protocol == "fresh-pool") {  // a single candidate cannot be split: taught and measured alike
          shared.taught[t].push_back(shared.test[t].back());
        }
        continue;
      }
      // fresh-pool: a seeded permutation of the candidates; the first ceil(n / 2) are taught,
      // the others measured.
      std::vector<std::size_t> order(s.trajectories.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      Rng split(derive_seed(derive_seed(options.seed ^ 0xf4e5bULL, t), test_index));
      for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[static_cast<std::size_t>(split() % i)]);
      const std::size_t half = (order.size() + 1) / 2;
      for (const bool taught : {true, false}) {
        std::vector<std::size_t> members(taught ? order.begin() : order.begin() + static_cast<std::ptrdiff_t>(half),
                                         taught ? order.begin() + static_cast<std::ptrdiff_t>(half) : order.end());
        std::sort(members.begin(), members.end());
        std::vector<double> pool_judgement;
        for (const std::size_t m : members) pool_judgement.push_back(judgement[m]);
        const std::string suffix = taught ? "#taught" : "#measured";
        shared.pools.push_back(pool_of(s, members, suffix));
        Eigen::MatrixXd pool_rows(static_cast<Eigen::Index>(members.size()), rows[t][k].cols());
        for (std::size_t i = 0; i < members.size(); ++i)
          pool_rows.row(static_cast<Eigen::Index>(i)) = rows[t][k].row(static_cast<Eigen::Index>(members[i]));
        Prepared p = prepared_of(shared.pools.back(), pool_rows, context + suffix, shared.scaling, std::move(pool_judgement));
        p.test_index = test_index;
        locate(p);
        p.members = members;
        (taught ? shared.taught[t] : shared.test[t]).push_back(std::move(p));
      }
    }
  }
  shared.population_train.clear();
  for (UserModel* member : options.population) {
    auto& by_task = shared.population_train.emplace_back(shared.train);
    for (auto& task : by_task)
      for (Prepared& p : task) {
        p.judgement = member->score(*p.scenario, p.scenario->trajectories);
        p.best = *std::max_element(p.judgement.begin(), p.judgement.end());
      }
  }
}

/// The control of one run: a copy of `base` whose judgements are permuted among each
/// scenario's candidates (Fisher-Yates, the generator seeded from the run's seed, the task and
/// the scenario), every pool taking its members' share of its scenario's permutation.
std::unique_ptr<Shared> with_shuffled_labels(const Shared& base, std::uint64_t seed) {
  auto out = std::unique_ptr<Shared>(new Shared{base.dataset, base.options, base.scaling, base.feature_groups, base.train,
                                                base.test, base.taught, {}, base.user_mutex});
  out->parallel = base.parallel;
  out->population_train = base.population_train;  // the population's judgement is not the user's: kept
  for (auto* group : {&out->train, &out->test, &out->taught})
    for (auto& task : *group)
      for (Prepared& p : task) {
        std::vector<double> judgement = *p.full_judgement;
        Rng shuffle(derive_seed(derive_seed(seed ^ 0x5b0ffULL, p.task), p.scenario_index));
        for (std::size_t i = judgement.size(); i > 1; --i)
          std::swap(judgement[i - 1], judgement[static_cast<std::size_t>(shuffle() % i)]);
        if (!p.members.empty()) {
          std::vector<double> pool;
          for (const std::size_t m : p.members) pool.push_back(judgement[m]);
          judgement = std::move(pool);
        }
        p.judgement = std::move(judgement);
        p.best = *std::max_element(p.judgement.begin(), p.judgement.end());
      }
  return out;
}

}  // namespace coactive::eval_detail
