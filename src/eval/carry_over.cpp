// The carry-over experiment (docs/experiments.md, *Carry-over*): what a learner is taught,
// measured where it can fail, every row with its shuffled-label control beside it. One
// function per table; they share the rows' description and the cell formats below.
#include <deque>
#include <sstream>
#include <tuple>

#include "coactive/eval/linear_user.h"
#include "coactive/eval/rule_user.h"
#include "experiment_runs.h"

namespace coactive::experiment_detail {

namespace {

/// A row of a table: a learner, its C for MMP-online (fixed in advance, else in hindsight) and
/// its feature set.
struct Row {
  std::string label, learner;
  std::optional<std::vector<double>> grid;
  FeatureSet features = FeatureSet::kPaper;
};

const std::vector<double> fixed_c = {1.0};
constexpr FeatureSet kConditioned = FeatureSet::kTaskConditioned;
const std::vector<std::string> categories = {"manipulation", "environment", "human"};

/// What the tables read and write into; one method per table.
struct Tables {
  const Dataset& dataset;
  const EvalOptions& base;
  RunCache* cache;
  ExperimentOutput& out;
  std::ostringstream& md;
  void held_out();
  void cross_task();
  void fresh_pool();
  void held_out_noisy();
  void held_out_rule_users();
  void population_prior();
};

Variant variant(const Row& row, const std::string& setting, const std::string& protocol, bool shuffled) {
  Variant v{row.label, row.learner, setting, kRerank};
  v.protocol = protocol;
  v.shuffle_labels = shuffled;
  v.mmp_c_grid = row.grid;
  v.features = row.features;
  return v;
}

/// A mean, with its spread over seeds when there are several.
std::string spread(const EvalOptions& base, double mean, double sd) {
  std::ostringstream text;
  text << number(mean, 3);
  if (base.seeds > 1) text << " +-" << number(sd, 3);
  return text.str();
}

/// Teaching effort: sequences reaching the target nDCG@1, and their mean feedbacks to it.
std::string effort(const EvalResult& r) {
  std::ostringstream text;
  text << r.sequences_reaching_target << " of " << r.sequences;
  if (r.sequences_reaching_target > 0)
    text << " (" << number(static_cast<double>(r.feedbacks_to_target_sum) / static_cast<double>(r.sequences_reaching_target), 1)
         << ")";
  return text.str();
}

std::string pair(double a, double b) {
  std::ostringstream text;
  text << number(a, 3) << " (" << number(b, 3) << ")";
  return text.str();
}

/// Held-out, untrained.
void Tables::held_out() {
  const std::vector<Row> held_out_rows = {{"Geometric", "geometric", std::nullopt},
                                          {"Manual", "manual", std::nullopt},
                                          {"Oracle-svm (every training label of the task)", "oracle-svm", std::nullopt},
                                          {"MMP-online (C in hindsight)", "mmp-online", std::nullopt},
                                          {"MMP-online (C = 1, fixed)", "mmp-online", fixed_c},
                                          {"TPP", "tpp", std::nullopt},
                                          {"TPP-averaged", "tpp-averaged", std::nullopt},
                                          {"Bayes", "bayes", std::nullopt},
                                          {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                          {"Bayes-active (Bayes-blocks choosing its questions)", "bayes-active", std::nullopt},
                                          {"Oracle-svm, task-conditioned features", "oracle-svm", std::nullopt, kConditioned},
                                          {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned},
                                          {"Bayes-blocks, task-conditioned features", "bayes-blocks", std::nullopt, kConditioned}};
  EvalResult chance_source;
  md << "**Held-out, untrained** (feedback on the task's training scenarios, nDCG on its unseen test scenarios):\n\n"
     << "| learner | manipulation | environment | human | mean nDCG@1 | mean (nDCG@3) | control: mean nDCG@1 (nDCG@3) | feedbacks / iterations | tasks reaching nDCG@1 >= " << number(base.target_ndcg1, 2) << " (mean feedbacks to it) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : held_out_rows) {
    const EvalResult r = run(dataset, base, variant(row, "untrained", "held-out", false), cache);
    const EvalResult control = run(dataset, base, variant(row, "untrained", "held-out", true), cache);
    chance_source = r;
    nlohmann::json entry = result_json(variant(row, "untrained", "held-out", false), r);
    entry["control"] = result_json(variant(row, "untrained", "held-out", true), control);
    out.data["held_out"].push_back(entry);
    md << "| " << row.label;
    for (const std::string& c : categories) {
      const auto found = r.by_category.find(c);
      md << " | " << (found == r.by_category.end() ? std::string("-") : pair(found->second.first, found->second.second));
    }
    md << " | " << spread(base, r.mean_ndcg1, r.mean_ndcg1_std) << " | (" << number(r.mean_ndcg3, 3) << ") | "
       << pair(control.mean_ndcg1, control.mean_ndcg3) << " | " << r.feedbacks << " / " << r.rounds << " | " << effort(r)
       << " |\n";
  }
  md << "| chance (a uniformly random ranking) | | | | " << number(chance_source.chance_ndcg1, 3) << " | ("
     << number(chance_source.chance_ndcg3, 3) << ") | | | |\n\n";
  out.data["chance_ndcg1"] = chance_source.chance_ndcg1;
  out.data["chance_ndcg3"] = chance_source.chance_ndcg3;
}

/// Cross-task: pre-trained on the other tasks, then taught on the new one.
void Tables::cross_task() {
  if (dataset.tasks.size() < 2) return;
  const std::vector<Row> cross_task_rows = {{"Oracle-svm (every other task's training labels)", "oracle-svm", std::nullopt},
                                            {"MMP-online (C = 1, fixed)", "mmp-online", fixed_c},
                                            {"TPP", "tpp", std::nullopt},
                                            {"TPP-averaged", "tpp-averaged", std::nullopt},
                                            {"Bayes", "bayes", std::nullopt},
                                            {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                            {"Bayes-active (Bayes-blocks choosing its questions)", "bayes-active", std::nullopt},
                                            {"Oracle-svm, task-conditioned features", "oracle-svm", std::nullopt, kConditioned},
                                            {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned},
                                            {"Bayes-blocks, task-conditioned features", "bayes-blocks", std::nullopt, kConditioned}};
  md << "**Cross-task** (pre-trained by the coactive loop on the suite's other tasks, the new task left out; then "
        "feedback on the new task's training scenarios, nDCG on its test scenarios): nDCG@1 (nDCG@3)\n\n"
     << "| learner | before any feedback (t = 0) | after iteration 1 | mean over iterations | control: t = 0 | control: mean | feedbacks / iterations | tasks reaching nDCG@1 >= " << number(base.target_ndcg1, 2) << " (mean feedbacks to it) |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : cross_task_rows) {
    const EvalResult r = run(dataset, base, variant(row, "pretrained", "held-out", false), cache);
    const EvalResult control = run(dataset, base, variant(row, "pretrained", "held-out", true), cache);
    nlohmann::json entry = result_json(variant(row, "pretrained", "held-out", false), r);
    entry["control"] = result_json(variant(row, "pretrained", "held-out", true), control);
    out.data["cross_task"].push_back(entry);
    md << "| " << row.label << " | " << pair(r.initial_ndcg1, r.initial_ndcg3) << " | " << pair(r.ndcg1.front(), r.ndcg3.front())
       << " | " << spread(base, r.mean_ndcg1, r.mean_ndcg1_std) << " (" << number(r.mean_ndcg3, 3) << ") | "
       << pair(control.initial_ndcg1, control.initial_ndcg3) << " | " << pair(control.mean_ndcg1, control.mean_ndcg3)
       << " | " << r.feedbacks << " / " << r.rounds << " | " << effort(r) << " |\n";
  }
  md << "\n";
}

/// Fresh pool: taught on half of each test scenario's candidates, measured on the other half.
void Tables::fresh_pool() {
  const std::vector<Row> fresh_pool_rows = {{"Geometric", "geometric", std::nullopt},
                                            {"Manual", "manual", std::nullopt},
                                            {"MMP-online (C = 1, fixed)", "mmp-online", fixed_c},
                                            {"TPP", "tpp", std::nullopt},
                                            {"TPP-averaged", "tpp-averaged", std::nullopt},
                                            {"Bayes", "bayes", std::nullopt},
                                            {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                            {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned},
                                            {"Bayes-blocks, task-conditioned features", "bayes-blocks", std::nullopt, kConditioned}};
  md << "**Fresh pool, untrained** (each test scenario's candidates split at random into two halves; feedback on "
        "one, nDCG on the other, which the learner never ranks for the user):\n\n"
     << "| learner | mean nDCG@1 (nDCG@3) | control | feedbacks / iterations |\n|---|---|---|---|\n";
  EvalResult pool_chance;
  for (const Row& row : fresh_pool_rows) {
    const EvalResult r = run(dataset, base, variant(row, "untrained", "fresh-pool", false), cache);
    const EvalResult control = run(dataset, base, variant(row, "untrained", "fresh-pool", true), cache);
    pool_chance = r;
    nlohmann::json entry = result_json(variant(row, "untrained", "fresh-pool", false), r);
    entry["control"] = result_json(variant(row, "untrained", "fresh-pool", true), control);
    out.data["fresh_pool"].push_back(entry);
    md << "| " << row.label << " | " << spread(base, r.mean_ndcg1, r.mean_ndcg1_std) << " (" << number(r.mean_ndcg3, 3)
       << ") | " << pair(control.mean_ndcg1, control.mean_ndcg3) << " | " << r.feedbacks << " / " << r.rounds << " |\n";
  }
  md << "| chance | " << pair(pool_chance.chance_ndcg1, pool_chance.chance_ndcg3) << " | | |\n\n";
}

/// Under a noisy, indifferent user: does the lead over TPP survive?
void Tables::held_out_noisy() {
  const std::vector<Row> noisy_rows = {{"MMP-online (C = 1, fixed)", "mmp-online", fixed_c},
                                       {"TPP", "tpp", std::nullopt},
                                       {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                       {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned},
                                       {"Bayes-blocks, task-conditioned features", "bayes-blocks", std::nullopt, kConditioned}};
  constexpr double kSigma = 0.5, kMargin = 0.5;
  md << "**Held-out, untrained, a noisy and indifferent user** (feedback chosen from the judgement plus normal noise of "
        "sigma "
     << tick_label(kSigma) << " Likert points, a candidate preferred only when it looks better by more than "
     << tick_label(kMargin) << "; nDCG on the judgement itself):\n\n"
     << "| learner | mean nDCG@1 (nDCG@3) | control | feedbacks / iterations |\n|---|---|---|---|\n";
  out.data["held_out_noisy"] = nlohmann::json::array();
  for (const Row& row : noisy_rows) {
    Variant v = variant(row, "untrained", "held-out", false);
    v.feedback_noise = kSigma;
    v.feedback_margin = kMargin;
    Variant c = v;
    c.shuffle_labels = true;
    const EvalResult r = run(dataset, base, v, cache);
    const EvalResult control = run(dataset, base, c, cache);
    nlohmann::json entry = result_json(v, r);
    entry["control"] = result_json(c, control);
    out.data["held_out_noisy"].push_back(entry);
    md << "| " << row.label << " | " << spread(base, r.mean_ndcg1, r.mean_ndcg1_std) << " (" << number(r.mean_ndcg3, 3) << ") | "
       << pair(control.mean_ndcg1, control.mean_ndcg3) << " | " << r.feedbacks << " / " << r.rounds << " |\n";
  }
  md << "\n";
}

/// Held-out under the second family of simulated users: rule users, not linear in phi.
void Tables::held_out_rule_users() {
  const std::vector<Row> rows = {{"Geometric", "geometric", std::nullopt},
                                 {"Manual", "manual", std::nullopt},
                                 {"Oracle-svm (every training label of the task)", "oracle-svm", std::nullopt},
                                 {"MMP-online (C = 1, fixed)", "mmp-online", fixed_c},
                                 {"TPP", "tpp", std::nullopt},
                                 {"TPP-averaged", "tpp-averaged", std::nullopt},
                                 {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                 {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned},
                                 {"Bayes-blocks, task-conditioned features", "bayes-blocks", std::nullopt, kConditioned}};
  constexpr std::uint64_t kUsers = 3;
  std::vector<RuleUser> users;
  for (std::uint64_t k = 1; k <= kUsers; ++k) users.emplace_back(dataset, k);
  std::vector<std::vector<double>> labels;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) labels.push_back(s.labels);
  nlohmann::json section = {{"labels_linear_r2", linear_fit_r2(dataset, labels)}, {"users", nlohmann::json::array()}};
  md << "**Held-out, untrained, rule users** (a second family of simulated users whose judgement is not linear in phi: "
        "rules drawn at random over the features, with thresholds, interactions of two features and conditions on the "
        "held object's attributes, the worst offence weighing most; docs/protocol.md, *Rule users*). nDCG@1 per user, "
        "with the shuffled-label control in brackets:\n\n| learner";
  for (const RuleUser& u : users) md << " | " << u.name();
  md << " | mean nDCG@1 | mean control |\n|---|";
  for (std::size_t k = 0; k < users.size(); ++k) md << "---|";
  md << "---|---|\n";
  std::vector<EvalResult> chance(users.size());
  std::vector<nlohmann::json> entries(users.size(), nlohmann::json::array());
  for (const Row& row : rows) {
    md << "| " << row.label;
    double sum = 0.0, control_sum = 0.0;
    for (std::size_t k = 0; k < users.size(); ++k) {
      Variant v = variant(row, "untrained", "held-out", false);
      v.user = &users[k];
      Variant c = v;
      c.shuffle_labels = true;
      const EvalResult r = run(dataset, base, v, cache);
      const EvalResult control = run(dataset, base, c, cache);
      chance[k] = r;
      nlohmann::json entry = result_json(v, r);
      entry["control"] = result_json(c, control);
      entries[k].push_back(entry);
      sum += r.mean_ndcg1;
      control_sum += control.mean_ndcg1;
      md << " | " << number(r.mean_ndcg1, 3) << " (" << number(control.mean_ndcg1, 3) << ")";
    }
    const auto n = static_cast<double>(users.size());
    md << " | " << number(sum / n, 3) << " | " << number(control_sum / n, 3) << " |\n";
  }
  md << "| chance (a uniformly random ranking)";
  for (const EvalResult& r : chance) md << " | " << number(r.chance_ndcg1, 3);
  md << " | | |\n| linear fit R^2 of the user's scores on phi";
  for (std::size_t k = 0; k < users.size(); ++k) {
    RuleUser& u = users[k];
    std::vector<std::vector<double>> scores;
    for (const Task& task : dataset.tasks)
      for (const Scenario& s : task.scenarios) scores.push_back(u.score(s, s.trajectories));
    const double r2 = linear_fit_r2(dataset, scores);
    nlohmann::json described = nlohmann::json::array();
    for (const PreferenceRule& rule : u.rules()) described.push_back(rule.describe());
    section["users"].push_back({{"name", u.name()}, {"linear_r2", r2}, {"rules", described},
                                {"chance_ndcg1", chance[k].chance_ndcg1}, {"runs", entries[k]}});
    md << " | " << number(r2, 2);
  }
  md << " | | |\n\nThe dataset's own labels have a linear fit R^2 of " << number(section["labels_linear_r2"].get<double>(), 2)
     << " on the same features. The rules (penalty, condition):\n\n";
  for (const RuleUser& u : users) {
    md << "- `" << u.name() << "`: ";
    for (std::size_t i = 0; i < u.rules().size(); ++i) md << (i ? "; " : "") << u.rules()[i].describe();
    md << "\n";
  }
  md << "\n";
  out.data["held_out_rule_users"] = section;
}

/// A population prior: each study user in turn is the new user, taught from a learner the
/// other study users pre-trained.
void Tables::population_prior() {
  if (base.study_users.size() < 2 || dataset.tasks.size() < 2) return;
  // Every run asks each study user about every scenario: scored once.
  std::deque<MemoizedUser> memoized;
  std::vector<UserModel*> users;
  for (UserModel* user : base.study_users) users.push_back(&memoized.emplace_back(*user));
  const std::vector<Row> rows = {{"TPP", "tpp", std::nullopt},
                                 {"Bayes-blocks", "bayes-blocks", std::nullopt},
                                 {"TPP, task-conditioned features", "tpp", std::nullopt, kConditioned}};
  md << "**Population prior** (each of the suite's simulated study users (docs/expert.md: ";
  for (std::size_t k = 0; k < users.size(); ++k) md << (k ? ", " : "") << users[k]->name();
  md << ") in turn is the new user; the others are the population. Held-out: feedback from the new user on each task's "
        "training scenarios, nDCG of the new user's judgement on its test scenarios, averaged over the new users). "
        "nDCG@1, t = 0 / mean over iterations:\n\n"
     << "| learner | untrained | own other tasks (cross-task) | population, every task | population, task left out | "
        "control: population, every task, the new user's judgement shuffled |\n|---|---|---|---|---|---|\n";
  nlohmann::json section = nlohmann::json::array();
  for (const Row& row : rows) {
    struct Cell {
      double initial = 0.0, mean = 0.0;
    };
    Cell untrained, own, everywhere, left_out, control;
    nlohmann::json per_user = nlohmann::json::array();
    for (UserModel* user : users) {
      std::vector<UserModel*> others;
      for (UserModel* other : users)
        if (other != user) others.push_back(other);
      Variant u = variant(row, "untrained", "held-out", false);
      u.user = user;
      Variant o = variant(row, "pretrained", "held-out", false);
      o.user = user;
      o.pretraining = "other-tasks";
      Variant e = o;
      e.population = others;
      e.pretraining = "all-tasks";
      Variant l = e;
      l.pretraining = "other-tasks";
      Variant c = e;
      c.shuffle_labels = true;
      const auto n = static_cast<double>(users.size());
      nlohmann::json entry = {{"user", user->name()}};
      for (auto [variant_of, cell, key] : {std::tuple{&u, &untrained, "untrained"}, std::tuple{&o, &own, "own_other_tasks"},
                                           std::tuple{&e, &everywhere, "population_every_task"},
                                           std::tuple{&l, &left_out, "population_task_left_out"},
                                           std::tuple{&c, &control, "control"}}) {
        const EvalResult r = run(dataset, base, *variant_of, cache);
        cell->initial += r.initial_ndcg1 / n;
        cell->mean += r.mean_ndcg1 / n;
        entry[key] = result_json(*variant_of, r);
      }
      per_user.push_back(entry);
    }
    section.push_back({{"label", row.label}, {"learner", row.learner}, {"features", feature_set_name(row.features)},
                       {"users", per_user}});
    auto cell = [](const Cell& c) { return number(c.initial, 3) + " / " + number(c.mean, 3); };
    md << "| " << row.label << " | " << cell(untrained) << " | " << cell(own) << " | " << cell(everywhere) << " | "
       << cell(left_out) << " | " << cell(control) << " |\n";
  }
  md << "\n";
  out.data["population_prior"] = section;
}

}  // namespace

ExperimentOutput carry_over_experiment(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  ExperimentOutput out;
  out.name = "carry-over";
  out.data = {{"experiment", out.name}, {"held_out", nlohmann::json::array()}, {"cross_task", nlohmann::json::array()},
              {"fresh_pool", nlohmann::json::array()}};
  std::ostringstream md;
  md << "### Carry-over: held-out, cross-task and fresh-pool nDCG, each with its shuffled-label control\n\n"
     << "Dataset `" << dataset.name << "` (" << dataset.tasks.size() << " tasks), " << base.iterations
     << " iterations per task (held-out, cross-task) or test scenario (fresh-pool), seed " << base.seed
     << (base.seeds > 1 ? " (" + std::to_string(base.seeds) + " seeds: mean +- sd over seeds)" : std::string())
     << ", user: " << (base.user ? base.user->name() : std::string("the dataset's labels"))
     << ", click-one-to-replace-top feedback. nDCG@1 (nDCG@3), averaged over the " << base.iterations
     << " iterations (not over the feedbacks given, which are counted apart). *Control*: the same run with the user's "
        "judgement shuffled among each scenario's candidates; a learner that only memorises scores as high there.\n\n";
  Tables tables{dataset, base, cache, out, md};
  tables.held_out();
  tables.cross_task();
  tables.fresh_pool();
  tables.held_out_noisy();
  tables.held_out_rule_users();
  tables.population_prior();
  // The held-out curves with their t = 0 point.
  Figure figure{"Held-out nDCG@1 against iterations (" + dataset.name + ")", "iterations", "nDCG@1", {}, {}};
  for (const auto& entry : out.data["held_out"]) {
    Series line{entry["label"].get<std::string>(), {0.0}, {entry["initial_ndcg1"].get<double>()}};
    const auto y = entry["ndcg1"].get<std::vector<double>>();
    for (std::size_t i = 0; i < y.size(); ++i) line.x.push_back(static_cast<double>(i + 1)), line.y.push_back(y[i]);
    figure.series.push_back(line);
  }
  md << "![" << figure.title << "](carry-over.svg)\n\n";
  out.figures.push_back({"carry-over", figure});
  out.markdown = md.str();
  return out;
}

}  // namespace coactive::experiment_detail
