#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/eval/evaluation.h"

namespace coactive {

/// One line of a figure.
struct Series {
  std::string name;
  std::vector<double> x, y;
  bool dashed = false;
};

/// A line chart (or, with `bars`, a grouped bar chart: one group per x label, one bar per series).
struct Figure {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<std::string> bar_groups;  ///< non-empty: a bar chart, series[i].y[g] is the bar of group g
};

/// The figure as a standalone SVG document (readable in any browser).
std::string render_svg(const Figure& figure);

/// The outcome of one of the paper's experiments (docs/experiments.md).
struct ExperimentOutput {
  std::string name;
  nlohmann::json data;                                ///< every number behind the tables and figures
  std::vector<std::pair<std::string, Figure>> figures;  ///< file stem, figure
  std::string markdown;                               ///< tables and figure links (figures as `STEM.svg`)
};

/// Names of the experiments: "algorithms", "generalization", "feedback", "oracle", "regret",
/// "waypoint", "noise".
std::vector<std::string> experiment_names();

/// Results of the runs already made on one dataset with one `base`, shared by the experiments
/// of a report: a run is fixed by its learner, setting, feedback model, feedback noise and margin, so the
/// experiments that need the same run (TPP untrained with re-rank feedback is in five of
/// them) compute it once.
struct RunCache {
  std::map<std::string, EvalResult> results;
};

/// Runs one experiment on a featurised dataset. `base` gives the iterations, seeds, threads,
/// user and progress; each experiment sets the learner, feedback and setting it needs.
/// @throws InputError naming "experiment" for an unknown name
ExperimentOutput run_experiment(const std::string& name, const Dataset& dataset, const EvalOptions& base,
                                RunCache* cache = nullptr);

}  // namespace coactive
