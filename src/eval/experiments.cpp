#include "coactive/eval/experiments.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "coactive/core/error.h"
#include "coactive/eval/linear_user.h"
#include "experiment_runs.h"

namespace coactive {

using namespace experiment_detail;

std::vector<std::string> experiment_names() {
  return {"carry-over", "algorithms", "generalization", "feedback", "oracle", "regret", "waypoint", "noise"};
}

namespace experiment_detail {

double effective_noise(const EvalOptions& base, const Variant& v) { return v.feedback_noise.value_or(base.feedback_noise); }
double effective_margin(const EvalOptions& base, const Variant& v) { return v.feedback_margin.value_or(base.feedback_margin); }

nlohmann::json result_json(const Variant& v, const EvalResult& r) {
  nlohmann::json by_category = nlohmann::json::object();
  for (const auto& [category, means] : r.by_category) by_category[category] = {{"mean_ndcg1", means.first}, {"mean_ndcg3", means.second}};
  nlohmann::json out = {{"label", v.label},         {"learner", v.learner},          {"setting", v.setting},
                        {"feedback", feedback_model_name(v.feedback)}, {"ndcg1", r.ndcg1}, {"ndcg3", r.ndcg3},
                        {"ndcg1_std", r.ndcg1_std}, {"ndcg3_std", r.ndcg3_std},      {"mean_ndcg1", r.mean_ndcg1},
                        {"mean_ndcg3", r.mean_ndcg3}, {"by_category", by_category}, {"regret", r.regret},
                        {"feedbacks", r.feedbacks}, {"corrections_failed", r.corrections_failed}, {"tasks", r.tasks}};
  out["initial_ndcg1"] = r.initial_ndcg1;
  out["initial_ndcg3"] = r.initial_ndcg3;
  out["chance_ndcg1"] = r.chance_ndcg1;
  out["chance_ndcg3"] = r.chance_ndcg3;
  out["mean_ndcg1_std"] = r.mean_ndcg1_std;
  out["mean_ndcg3_std"] = r.mean_ndcg3_std;
  out["rounds"] = r.rounds;
  out["teaching_effort"] = {{"sequences", r.sequences},
                            {"reached", r.sequences_reaching_target},
                            {"feedbacks_to_target_sum", r.feedbacks_to_target_sum}};
  if (v.protocol) out["protocol"] = *v.protocol;
  if (v.shuffle_labels) out["shuffle_labels"] = true;
  if (v.features) out["features"] = feature_set_name(*v.features);
  if (v.feedback_noise) out["feedback_noise"] = *v.feedback_noise;
  if (v.feedback_margin) out["feedback_margin"] = *v.feedback_margin;
  if (r.hindsight)
    out["hindsight"] = {{"grid", r.hindsight->grid}, {"mean_ndcg1", r.hindsight->mean_ndcg1},
                        {"mean_ndcg3", r.hindsight->mean_ndcg3}, {"picked_c", r.hindsight->picked}};
  if (r.regret_reference) out["regret_reference"] = regret_reference_to_json(*r.regret_reference);
  return out;
}

EvalResult run(const Dataset& dataset, const EvalOptions& base, const Variant& v, RunCache* cache) {
  std::ostringstream key_text;
  key_text << v.learner << "|" << v.setting << "|" << feedback_model_name(v.feedback) << "|" << std::setprecision(17)
           << effective_noise(base, v) << "|" << effective_margin(base, v) << "|" << v.protocol.value_or(base.protocol) << "|"
           << (v.shuffle_labels ? "shuffled" : "labels") << "|" << feature_set_name(v.features.value_or(base.features)) << "|"
           << (v.user ? v.user->name() : base.user ? base.user->name() : std::string("labels"));
  for (const double c : v.mmp_c_grid.value_or(base.mmp_c_grid)) key_text << "|" << c;
  {
    EvalOptions effective = base;
    effective.protocol = v.protocol.value_or(base.protocol);
    if (v.pretraining) effective.pretraining = *v.pretraining;
    key_text << "|" << pretraining_tasks(effective);
  }
  key_text << "|population";
  for (const UserModel* member : v.population) key_text << "|" << member->name();
  const std::string key = key_text.str();
  if (cache)
    if (const auto found = cache->results.find(key); found != cache->results.end()) return found->second;
  EvalOptions options = base;
  options.learner = v.learner;
  options.setting = v.setting;
  options.feedback = v.feedback;
  options.feedback_noise = effective_noise(base, v);
  options.feedback_margin = effective_margin(base, v);
  if (v.protocol) options.protocol = *v.protocol;
  options.shuffle_labels = v.shuffle_labels;
  if (v.mmp_c_grid) options.mmp_c_grid = *v.mmp_c_grid;
  if (v.features) options.features = *v.features;
  if (v.user) options.user = v.user;
  options.population = v.population;
  if (v.pretraining) options.pretraining = *v.pretraining;
  EvalResult result = run_evaluation(dataset, options);
  if (cache) cache->results[key] = result;
  return result;
}

}  // namespace experiment_detail

namespace {

std::vector<double> iterations_axis(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = static_cast<double>(i + 1);
  return x;
}

std::string context_line(const Dataset& dataset, const EvalOptions& base, bool own_noise = false) {
  std::ostringstream s;
  s << "Dataset `" << dataset.name << "` (" << dataset.tasks.size() << " tasks), " << base.iterations
    << " iterations per " << (base.protocol == "held-out" ? "task" : "test scenario") << ", seed " << base.seed << (base.seeds > 1 ? " (" + std::to_string(base.seeds) + " seeds)" : "")
    << ", user: " << (base.user ? base.user->name() : std::string("the dataset's labels"))
    << (base.feedback_noise > 0.0 && !own_noise ? ", feedback noise " + tick_label(base.feedback_noise) : std::string())
    << (base.feedback_margin > 0.0 && !own_noise ? ", feedback margin " + tick_label(base.feedback_margin) : std::string())
    << ", protocol: " << base.protocol << "; pre-trained runs pre-train on "
    << (pretraining_tasks(base) == "all-tasks" ? "every task's training scenarios (the evaluated task's included)"
                                               : "the other tasks' training scenarios (the evaluated task left out)")
    << ".\n\n";
  return s.str();
}

/// The chance level under a table (every run of one protocol measures the same scenarios).
std::string chance_line(const EvalResult& r) {
  std::ostringstream s;
  s << "\nChance level (the expected nDCG of a uniformly random ranking of the measured scenarios): nDCG@1 "
    << number(r.chance_ndcg1, 3) << ", nDCG@3 " << number(r.chance_ndcg3, 3) << ".\n";
  return s.str();
}


/// The shuffled-label control of a run: the same variant with the user's judgement permuted
/// among each scenario's candidates (docs/protocol.md, *The control*). A learner that only
/// memorises the set it is shown scores as high there as with the real judgement.
Variant control_of(Variant v) {
  v.shuffle_labels = true;
  return v;
}

/// The algorithm comparison's rows next to the paper's Table 2 (untrained setting), for the
/// suites built after it.
void paper_table(std::ostringstream& md, const Dataset& dataset, const nlohmann::json& runs) {
  struct PaperRow {
    const char* suite;
    const char* label;
    double values[8];  // nDCG@1, nDCG@3 for manipulation, environment, human, mean
  };
  static const PaperRow kPaper[] = {
      {"grocery", "Geometric", {.46, .48, .45, .39, .31, .30, .40, .39}},
      {"grocery", "Manual", {.61, .62, .77, .77, .33, .31, .57, .57}},
      {"grocery", "MMP-online (untrained)", {.47, .50, .54, .56, .33, .30, .45, .46}},
      {"grocery", "TPP (untrained)", {.88, .84, .90, .85, .90, .80, .89, .83}},
      {"household", "Geometric", {.36, .54, .43, .38, .36, .27, .38, .40}},
      {"household", "Manual", {.53, .55, .39, .53, .40, .37, .44, .48}},
      {"household", "MMP-online (untrained)", {.83, .82, .42, .51, .36, .33, .54, .55}},
      {"household", "TPP (untrained)", {.93, .92, .85, .75, .78, .66, .85, .78}},
  };
  bool paper_suite = false;
  for (const PaperRow& row : kPaper) paper_suite = paper_suite || dataset.name == row.suite;
  if (!paper_suite) return;
  md << "\nNext to the paper's Table 2 (untrained setting, its own suite and expert), nDCG@1 (nDCG@3):\n\n"
     << "| algorithm | paper: manipulation | environment | human | mean | this run: mean | difference of the mean nDCG@1 |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const PaperRow& row : kPaper) {
    if (dataset.name != row.suite) continue;
    md << "| " << row.label;
    for (int c = 0; c < 4; ++c) md << " | " << number(row.values[2 * c], 2) << " (" << number(row.values[2 * c + 1], 2) << ")";
    for (const auto& runj : runs)
      if (runj["label"] == row.label) {
        const double ours1 = runj["mean_ndcg1"].get<double>(), ours3 = runj["mean_ndcg3"].get<double>();
        md << " | " << number(ours1, 2) << " (" << number(ours3, 2) << ") | " << (ours1 >= row.values[6] ? "+" : "")
           << number(ours1 - row.values[6], 2);
      }
    md << " |\n";
  }
}

/// The round-1 target: untrained TPP above every untrained baseline in every category.
void tpp_ahead_lines(std::ostringstream& md, const nlohmann::json& runs) {
  const nlohmann::json* tpp = nullptr;
  for (const auto& runj : runs)
    if (runj["label"] == "TPP (untrained)") tpp = &runj;
  for (const char* metric : {"mean_ndcg1", "mean_ndcg3"}) {
    std::string behind;
    for (const auto& runj : runs) {
      const std::string label = runj["label"].get<std::string>();
      if (!tpp || label.rfind("TPP", 0) == 0 || label.find("pre-trained") != std::string::npos) continue;
      for (const auto& [category, means] : runj["by_category"].items())
        if ((*tpp)["by_category"].contains(category)) {
          const double ours = (*tpp)["by_category"][category][metric].get<double>(), theirs = means[metric].get<double>();
          if (ours <= theirs)
            behind += (behind.empty() ? "" : ", ") + label + " in " + category + " (" + number(ours) + " vs " + number(theirs) + ")";
        }
    }
    md << "\nUntrained TPP above every untrained baseline in every category ("
       << (std::string(metric) == "mean_ndcg1" ? "nDCG@1" : "nDCG@3")
       << "): " << (behind.empty() ? std::string("yes") : "no; at or below " + behind) << ".\n";
  }
}

ExperimentOutput algorithms(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  const std::vector<Variant> variants = {{"Geometric", "geometric", "untrained", kRerank},
                                         {"Manual", "manual", "untrained", kRerank},
                                         {"MMP-online (untrained)", "mmp-online", "untrained", kRerank},
                                         {"MMP-online (pre-trained)", "mmp-online", "pretrained", kRerank},
                                         {"TPP (untrained)", "tpp", "untrained", kRerank},
                                         {"TPP (pre-trained)", "tpp", "pretrained", kRerank}};
  ExperimentOutput out;
  out.name = "algorithms";
  out.data = {{"experiment", out.name}, {"runs", nlohmann::json::array()}};
  const std::vector<std::string> categories = {"manipulation", "environment", "human"};
  std::ostringstream md;
  md << "### Algorithm comparison (nDCG@1 (nDCG@3), averaged over " << base.iterations << " iterations)\n\n"
     << context_line(dataset, base)
     << "*Control*: the same run with the user's judgement shuffled among each scenario's candidates; a learner that "
        "only memorises the set it is shown scores as high there.\n\n"
     << "| algorithm | manipulation centric | environment centric | human centric | mean | control: mean |\n"
        "|---|---|---|---|---|---|\n";
  Figure figure{"Mean nDCG@3 over " + std::to_string(base.iterations) + " iterations, " + dataset.name, "category", "nDCG@3", {},
                {"manipulation", "environment", "human", "mean"}};
  for (const Variant& v : variants) {
    const EvalResult r = run(dataset, base, v, cache);
    const EvalResult control = run(dataset, base, control_of(v), cache);
    out.data["runs"].push_back(result_json(v, r));
    out.data["runs"].back()["control"] = result_json(control_of(v), control);
    md << "| " << v.label;
    Series bars{v.label, {}, {}};
    for (const std::string& c : categories) {
      const auto found = r.by_category.find(c);
      if (found == r.by_category.end()) {
        md << " | -";
        bars.y.push_back(std::nan(""));
      } else {
        md << " | " << number(found->second.first, 2) << " (" << number(found->second.second, 2) << ")";
        bars.y.push_back(found->second.second);
      }
    }
    md << " | " << number(r.mean_ndcg1, 2) << " (" << number(r.mean_ndcg3, 2) << ") | " << number(control.mean_ndcg1, 2)
       << " (" << number(control.mean_ndcg3, 2) << ") |\n";
    bars.y.push_back(r.mean_ndcg3);
    figure.series.push_back(bars);
    if (r.hindsight) {
      std::ostringstream grid;
      for (std::size_t g = 0; g < r.hindsight->grid.size(); ++g)
        grid << (g ? ", " : "") << r.hindsight->grid[g] << ": " << number(r.hindsight->mean_ndcg3[g]);
      out.data["runs"].back()["hindsight_note"] = grid.str();
    }
  }
  md << chance_line(run(dataset, base, variants.front(), cache));
  paper_table(md, dataset, out.data["runs"]);
  tpp_ahead_lines(md, out.data["runs"]);
  md << "\nMMP-online's C was picked in hindsight (best mean nDCG@3), in its control too on the control's own labels:";
  for (const auto& runj : out.data["runs"])
    if (runj.contains("hindsight_note"))
      md << " " << runj["label"].get<std::string>() << " [" << runj["hindsight_note"].get<std::string>() << "] picked "
         << runj["hindsight"]["picked_c"].get<double>() << ";";
  md << "\n\n![" << figure.title << "](algorithms.svg)\n\n";
  out.figures.push_back({"algorithms", figure});
  out.markdown = md.str();
  return out;
}

ExperimentOutput generalization(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  const std::vector<Variant> variants = {{"TPP (untrained)", "tpp", "untrained", kRerank},
                                         {"TPP (pre-trained)", "tpp", "pretrained", kRerank},
                                         {"MMP-online (untrained)", "mmp-online", "untrained", kRerank},
                                         {"MMP-online (pre-trained)", "mmp-online", "pretrained", kRerank},
                                         {"Manual", "manual", "untrained", kRerank}};
  ExperimentOutput out;
  out.name = "generalization";
  out.data = {{"experiment", out.name}, {"splits", nlohmann::json::object()}};
  std::ostringstream md;
  md << "### Generalization to new environments and objects (nDCG@3 against iterations)\n\n" << context_line(dataset, base)
     << "| split | tasks |";
  for (const Variant& v : variants) md << " " << v.label << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < variants.size(); ++i) md << "---|";
  md << "\n";
  const std::vector<std::pair<std::string, std::string>> splits = {
      {"new-object", "Same environment, different object"},
      {"new-environment", "New environment, same object"},
      {"new-both", "New environment, different object"}};
  std::vector<EvalResult> results, controls;
  nlohmann::json runs = nlohmann::json::array();
  for (const Variant& v : variants) {
    results.push_back(run(dataset, base, v, cache));
    controls.push_back(run(dataset, base, control_of(v), cache));
    runs.push_back(result_json(v, results.back()));
    runs.back()["control"] = result_json(control_of(v), controls.back());
  }
  out.data["runs"] = runs;
  std::ostringstream control_md;  // the same table for the controls
  auto cell = [](const EvalResult::SplitCurves& c) {
    return " " + number(c.initial_ndcg3, 2) + " / " + number(c.ndcg3.front(), 2) + " -> " + number(c.ndcg3.back(), 2) + " |";
  };
  for (const auto& [split, title] : splits) {
    Figure figure{title + " (" + dataset.name + ")", "iterations", "nDCG@3", {}, {}};
    const auto found = results.front().by_split.find(split);
    if (found == results.front().by_split.end()) {
      for (std::ostringstream* table : {&md, &control_md}) {
        *table << "| " << split << " | 0 |";
        for (std::size_t i = 0; i < variants.size(); ++i) *table << " - |";
        *table << "\n";
      }
      continue;
    }
    nlohmann::json curves = nlohmann::json::array();
    md << "| " << split << " | " << found->second.tasks << " |";
    control_md << "| " << split << " | " << found->second.tasks << " |";
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const auto& c = results[k].by_split.at(split);
      const auto& shuffled = controls[k].by_split.at(split);
      curves.push_back({{"label", variants[k].label}, {"ndcg1", c.ndcg1}, {"ndcg3", c.ndcg3}, {"tasks", c.tasks},
                        {"initial_ndcg1", c.initial_ndcg1}, {"initial_ndcg3", c.initial_ndcg3},
                        {"control_ndcg3", shuffled.ndcg3}, {"control_initial_ndcg3", shuffled.initial_ndcg3}});
      Series line{variants[k].label, {0.0}, {c.initial_ndcg3}};
      for (std::size_t i = 0; i < c.ndcg3.size(); ++i) line.x.push_back(static_cast<double>(i + 1)), line.y.push_back(c.ndcg3[i]);
      figure.series.push_back(line);
      md << cell(c);
      control_md << cell(shuffled);
    }
    md << "\n";
    control_md << "\n";
    out.data["splits"][split] = curves;
    out.figures.push_back({"generalization-" + split, figure});
  }
  md << "\nCells: nDCG@3 before any feedback / after the first iteration -> after the last.\n\n"
     << "*Control*: the same runs with the user's judgement shuffled among each scenario's candidates:\n\n| split | tasks |";
  for (const Variant& v : variants) md << " " << v.label << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < variants.size(); ++i) md << "---|";
  md << "\n" << control_md.str() << chance_line(results.front()) << "\n";
  for (const auto& [stem, figure] : out.figures) md << "![" << figure.title << "](" << stem << ".svg)\n\n";
  out.markdown = md.str();
  return out;
}

ExperimentOutput curves(const Dataset& dataset, const EvalOptions& base, const std::string& name, const std::string& title,
                        const std::vector<Variant>& variants, bool ndcg1, RunCache* cache) {
  ExperimentOutput out;
  out.name = name;
  out.data = {{"experiment", name}, {"runs", nlohmann::json::array()}};
  const std::string metric = ndcg1 ? "nDCG@1" : "nDCG@3";
  Figure figure{title + " (" + dataset.name + ")", "iterations", metric, {}, {}};
  std::ostringstream md;
  md << "### " << title << " (" << metric << " against iterations)\n\n" << context_line(dataset, base)
     << "Each run is followed by its *control*: the same run with the user's judgement shuffled among each scenario's "
        "candidates (dashed in the figure); a learner that only memorises the set it is shown scores as high there.\n\n"
     << "| run | t = 0 | 1st | 5th | 10th | last | mean | feedbacks given / iterations |\n|---|---|---|---|---|---|---|---|\n";
  EvalResult last;
  // One row of the table and one line of the figure, from t = 0 (before any feedback).
  auto add = [&](const std::string& label, const EvalResult& r, bool control) {
    const auto& y = ndcg1 ? r.ndcg1 : r.ndcg3;
    const double initial = ndcg1 ? r.initial_ndcg1 : r.initial_ndcg3;
    Series line{label, {0.0}, {initial}, control};
    for (std::size_t i = 0; i < y.size(); ++i) line.x.push_back(static_cast<double>(i + 1)), line.y.push_back(y[i]);
    figure.series.push_back(line);
    auto at = [&](std::size_t i) { return i < y.size() ? number(y[i], 3) : std::string("-"); };
    md << "| " << label << " | " << number(initial, 3) << " | " << at(0) << " | " << at(4) << " | " << at(9) << " | "
       << number(y.back(), 3) << " | " << number(ndcg1 ? r.mean_ndcg1 : r.mean_ndcg3, 3) << " | " << r.feedbacks << " / "
       << r.rounds
       << (r.corrections_failed ? " (" + std::to_string(r.corrections_failed) + " corrections not re-planned)" : "")
       << " |\n";
  };
  for (const Variant& v : variants) {
    const EvalResult r = run(dataset, base, v, cache);
    const EvalResult control = run(dataset, base, control_of(v), cache);
    last = r;
    out.data["runs"].push_back(result_json(v, r));
    out.data["runs"].back()["control"] = result_json(control_of(v), control);
    add(v.label, r, false);
    add("control: " + v.label + ", labels shuffled", control, true);
  }
  md << chance_line(last);
  md << "\n![" << figure.title << "](" << name << ".svg)\n\n";
  out.figures.push_back({name, figure});
  out.markdown = md.str();
  return out;
}

ExperimentOutput oracle(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  ExperimentOutput out = curves(dataset, base, "oracle", "TPP against the fully supervised Oracle-svm",
                                {{"TPP (untrained)", "tpp", "untrained", kRerank},
                                 {"TPP (pre-trained)", "tpp", "pretrained", kRerank},
                                 {"Oracle-svm", "oracle-svm", "untrained", kRerank}},
                                false, cache);
  const auto& runs = out.data["runs"];
  const std::vector<double> oracle_curve = runs[2]["ndcg3"].get<std::vector<double>>();
  const double oracle_start = runs[2]["initial_ndcg3"].get<double>();
  std::ostringstream md;
  for (std::size_t k = 0; k < 2; ++k) {
    const std::vector<double> tpp = runs[k]["ndcg3"].get<std::vector<double>>();
    // The first iteration (0: before any feedback) at which TPP's nDCG@3 reaches Oracle-svm's.
    std::optional<std::size_t> passed;
    if (runs[k]["initial_ndcg3"].get<double>() >= oracle_start) passed = 0;
    for (std::size_t i = 0; i < tpp.size() && !passed; ++i)
      if (tpp[i] >= oracle_curve[i]) passed = i + 1;
    out.data["iterations_to_pass_oracle"][runs[k]["label"].get<std::string>()] =
        passed ? nlohmann::json(*passed) : nlohmann::json(nullptr);
    md << runs[k]["label"].get<std::string>() << " reaches Oracle-svm's nDCG@3 "
       << (!passed ? "not within " + std::to_string(tpp.size()) + " iterations"
                   : *passed == 0 ? std::string("before any feedback (t = 0)")
                                  : "at iteration " + std::to_string(*passed))
       << ". ";
  }
  out.markdown += md.str() + "\n\n";
  return out;
}

ExperimentOutput regret(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  const Variant v{"TPP (untrained)", "tpp", "untrained", kRerank};
  const EvalResult r = run(dataset, base, v, cache);
  ExperimentOutput out;
  out.name = "regret";
  out.data = {{"experiment", out.name}, {"run", result_json(v, r)}};
  const auto x = iterations_axis(r.regret.size());
  Figure figure{"Average regret of TPP (" + dataset.name + ")", "iterations T", "REG_T (Likert points)", {}, {}};
  figure.series.push_back({"TPP average regret", x, r.regret});
  // The O(1/sqrt T) shape through the first point, for comparison of the decay.
  std::vector<double> shape;
  for (std::size_t t = 1; t <= r.regret.size(); ++t) shape.push_back(r.regret.front() / std::sqrt(static_cast<double>(t)));
  figure.series.push_back({"REG_1 / sqrt(T)", x, shape, true});
  std::ostringstream md;
  md << "### Average regret\n\n" << context_line(dataset, base) << "REG_T after 1, 5, 10 and " << r.regret.size()
     << " iterations: " << number(r.regret.front());
  for (const std::size_t t : {std::size_t{5}, std::size_t{10}})
    if (t <= r.regret.size()) md << ", " << number(r.regret[t - 1]);
  md << ", " << number(r.regret.back()) << " (Likert points).";
  {
    // The control: regret against a judgement shuffled among each scenario's candidates.
    const EvalResult control = run(dataset, base, control_of(v), cache);
    out.data["control"] = result_json(control_of(v), control);
    figure.series.push_back({"control: TPP average regret, labels shuffled", x, control.regret, true});
    md << " Control (the judgement shuffled among each scenario's candidates): " << number(control.regret.front());
    for (const std::size_t t : {std::size_t{5}, std::size_t{10}})
      if (t <= control.regret.size()) md << ", " << number(control.regret[t - 1]);
    md << ", " << number(control.regret.back()) << ".";
  }
  if (const auto& ref = r.regret_reference) {
    md << " Theorem 1's reference 2C|w*|/(alpha sqrt T) with C = " << number(ref->feature_bound, 2) << ", |w*| = "
       << number(ref->w_star_norm, 3) << " (least-squares fit of the user's scores on phi, R^2 = " << number(ref->w_star_r2, 2)
       << ")";
    if (!ref->curve.empty()) {
      md << ", alpha = " << number(ref->alpha, 2) << " (from " << ref->alpha_samples << " feedbacks): "
         << number(ref->curve.front(), 1) << " at T = 1, " << number(ref->curve.back(), 1) << " at T = " << ref->curve.size();
      if (!ref->bound.empty())
        md << "; with the theorem's slack term (1/(alpha T)) sum xi_t for this alpha (mean slack "
           << number(ref->slack.back(), 2) << " at T = " << ref->slack.size() << "), " << number(ref->bound.back(), 1);
      md << ". The bound is loose by orders of magnitude (the user is far from linear in phi); its 1/sqrt T shape is drawn "
            "through the first point.";
      md << " Counting the rounds without feedback (ratio 0), alpha = " << number(ref->alpha_all_rounds, 2) << " over "
         << ref->alpha_all_rounds_samples << " rounds whose top was not the best.";
    } else {
      md << "; alpha could not be estimated (no feedback with known scores).";
    }
  }
  // The user for whom Theorem 1 holds: linear in phi (docs/protocol.md, *A linear user*).
  {
    LinearUser linear(dataset);
    Variant lv{"TPP (untrained), linear user", "tpp", "untrained", kRerank};
    lv.user = &linear;
    const EvalResult l = run(dataset, base, lv, cache);
    out.data["linear_user"] = result_json(lv, l);
    out.data["linear_user"]["labels_r2"] = linear.labels_r2();
    figure.series.push_back({"TPP average regret, linear user", x, l.regret});
    if (const auto& ref = l.regret_reference; ref && !ref->bound.empty()) {
      bool holds = true;
      for (std::size_t t = 0; t < l.regret.size() && t < ref->bound.size(); ++t) holds = holds && l.regret[t] <= ref->bound[t];
      md << "\n\n**A linear user** (s* = w* . phi', w* the least-squares fit of the labels, which it explains with R^2 = "
         << number(linear.labels_r2(), 2) << ", scaled so that every scenario's candidates lie in [1, 5]): Theorem 1 holds "
            "for it. REG_T after 1, 5, 10 and " << l.regret.size() << " iterations: " << number(l.regret.front());
      for (const std::size_t t : {std::size_t{5}, std::size_t{10}})
        if (t <= l.regret.size()) md << ", " << number(l.regret[t - 1]);
      md << ", " << number(l.regret.back()) << "; its w* recovered with R^2 = " << number(ref->w_star_r2, 3) << ", |w*| = "
         << number(ref->w_star_norm, 3) << ", alpha = " << number(ref->alpha, 2) << " over " << ref->alpha_samples
         << " feedbacks (" << number(ref->alpha_all_rounds, 2) << " counting the " << ref->alpha_all_rounds_samples
         << " rounds whose top was not the best), mean slack " << number(ref->slack.back(), 3) << " at T = " << ref->slack.size()
         << ": the bound 2C|w*|/(alpha sqrt T) + slack / alpha is " << number(ref->bound.front(), 1) << " at T = 1 and "
         << number(ref->bound.back(), 1) << " at T = " << ref->bound.size() << ", "
         << (holds ? "above the regret at every T, as the theorem says." : "BELOW the regret at some T.");
      out.data["linear_user"]["bound_holds"] = holds;
    }
  }
  md << "\n\n![" << figure.title << "](regret.svg)\n\n";
  out.figures.push_back({"regret", figure});
  out.markdown = md.str();
  return out;
}

// TPP and MMP-online (untrained, re-rank feedback) as the user's feedback gets noisier: the
// paper puts MMP-online's weakness down to its taking every feedback as optimal.
ExperimentOutput noise(const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  const std::vector<double> sigmas = {0.0, 0.25, 0.5, 1.0};
  const std::vector<double> margins = {0.0, 0.5};
  struct Compared {
    std::string label, learner, short_label;
  };
  const std::vector<Compared> learners = {{"TPP (untrained)", "tpp", "TPP"}, {"MMP-online (untrained)", "mmp-online", "MMP-online"}};
  ExperimentOutput out;
  out.name = "noise";
  out.data = {{"experiment", out.name}, {"feedback_noise", sigmas}, {"feedback_margin", margins}, {"runs", nlohmann::json::array()}};
  Figure figure{"Noisy feedback (" + dataset.name + ")", "feedback noise sigma (Likert points)", "mean nDCG@1", {}, {}};
  // results[margin][learner][sigma]
  std::vector<std::vector<std::vector<EvalResult>>> results(margins.size(), std::vector<std::vector<EvalResult>>(learners.size()));
  auto controls = results;
  for (std::size_t m = 0; m < margins.size(); ++m)
    for (std::size_t k = 0; k < learners.size(); ++k)
      for (const double sigma : sigmas) {
        Variant v{learners[k].label, learners[k].learner, "untrained", kRerank, sigma};
        v.feedback_margin = margins[m];
        results[m][k].push_back(run(dataset, base, v, cache));
        controls[m][k].push_back(run(dataset, base, control_of(v), cache));
        out.data["runs"].push_back(result_json(v, results[m][k].back()));
        out.data["runs"].back()["control"] = result_json(control_of(v), controls[m][k].back());
      }
  std::ostringstream md;
  md << "### Noisy feedback (mean nDCG@1 (nDCG@3) over " << base.iterations << " iterations, re-rank feedback)\n\n"
     << context_line(dataset, base, true)
     << "The user chooses its feedback from its judgement plus fresh normal noise of standard deviation sigma per "
        "candidate and round, preferring a candidate to the top only when it looks better by more than the margin; "
        "nDCG is measured on the judgement itself. *Control*: the same run with the judgement shuffled among each "
        "scenario's candidates.\n\n"
     << "| sigma | margin | TPP (untrained) | MMP-online (untrained) | MMP-online's C | TPP minus MMP-online | control: TPP | control: MMP-online |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  auto signed_number = [](double v) { return (v >= 0 ? "+" : "") + number(v, 3); };
  for (std::size_t m = 0; m < margins.size(); ++m)
    for (std::size_t i = 0; i < sigmas.size(); ++i) {
      const EvalResult& t = results[m][0][i];
      const EvalResult& c = results[m][1][i];
      md << "| " << tick_label(sigmas[i]) << " | " << tick_label(margins[m]) << " | " << number(t.mean_ndcg1, 3) << " ("
         << number(t.mean_ndcg3, 3) << ") | " << number(c.mean_ndcg1, 3) << " (" << number(c.mean_ndcg3, 3) << ") | "
         << (c.hindsight ? tick_label(c.hindsight->picked) : std::string("-")) << " | "
         << signed_number(t.mean_ndcg1 - c.mean_ndcg1) << " (" << signed_number(t.mean_ndcg3 - c.mean_ndcg3) << ") | "
         << number(controls[m][0][i].mean_ndcg1, 3) << " (" << number(controls[m][0][i].mean_ndcg3, 3) << ") | "
         << number(controls[m][1][i].mean_ndcg1, 3) << " (" << number(controls[m][1][i].mean_ndcg3, 3) << ") |\n";
    }
  for (std::size_t m = 0; m < margins.size(); ++m)
    for (std::size_t k = 0; k < learners.size(); ++k) {
      Series line{learners[k].short_label + (margins[m] > 0.0 ? ", margin " + tick_label(margins[m]) : std::string()),
                  sigmas, {}, m > 0};
      for (const EvalResult& r : results[m][k]) line.y.push_back(r.mean_ndcg1);
      figure.series.push_back(line);
    }
  md << "\n![" << figure.title << "](noise.svg)\n\n";
  out.figures.push_back({"noise", figure});
  out.markdown = md.str();
  return out;
}

ExperimentOutput dispatch(const std::string& name, const Dataset& dataset, const EvalOptions& base, RunCache* cache) {
  if (name == "carry-over") return carry_over_experiment(dataset, base, cache);
  if (name == "algorithms") return algorithms(dataset, base, cache);
  if (name == "generalization") return generalization(dataset, base, cache);
  if (name == "feedback")
    return curves(dataset, base, "feedback", "Weaker feedback: TPP (untrained)",
                  {{"click-one-to-replace-top", "tpp", "untrained", FeedbackModel::kClickOneToReplaceTop},
                   {"click-one-from-5", "tpp", "untrained", FeedbackModel::kClickOneFromFive},
                   {"approximate-argmax (the user sees 5 random; y_t the robot's top)", "tpp", "untrained",
                    FeedbackModel::kApproximateArgmax},
                   {"approximate-argmax-robot (the paper's reading: y_t the robot's best of 5 random)", "tpp", "untrained",
                    FeedbackModel::kApproximateArgmaxRobot}},
                  true, cache);
  if (name == "oracle") return oracle(dataset, base, cache);
  if (name == "regret") return regret(dataset, base, cache);
  if (name == "waypoint")
    return curves(dataset, base, "waypoint", "Waypoint-correction feedback: TPP (untrained)",
                  {{"re-rank (click-one-to-replace-top)", "tpp", "untrained", FeedbackModel::kClickOneToReplaceTop},
                   {"waypoint-correction", "tpp", "untrained", FeedbackModel::kWaypointCorrection},
                   {"mixed (re-rank or correction)", "tpp", "untrained", FeedbackModel::kMixed}},
                  false, cache);
  if (name == "noise") return noise(dataset, base, cache);
  return {};
}

}  // namespace

ExperimentOutput run_experiment(const std::string& name, const Dataset& dataset, const EvalOptions& base,
                                RunCache* cache) {
  ExperimentOutput out = dispatch(name, dataset, base, cache);
  if (out.name.empty()) {
    std::string known;
    for (const auto& n : experiment_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("", "experiment", "unknown experiment '" + name + "' (available: " + known + ")");
  }
  // What every run of the experiment shared.
  out.data["dataset"] = dataset.name;
  out.data["protocol"] = base.protocol;
  out.data["iterations"] = base.iterations;
  out.data["seed"] = base.seed;
  out.data["seeds"] = base.seeds;
  out.data["base_feedback_noise"] = base.feedback_noise;
  out.data["base_feedback_margin"] = base.feedback_margin;
  return out;
}

}  // namespace coactive
