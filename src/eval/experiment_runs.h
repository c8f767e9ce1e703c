#pragma once
// Internal to module eval: what the experiments (experiments.cpp, carry_over.cpp) share, the
// description of one run and the cached run itself.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/eval/experiments.h"

namespace coactive::experiment_detail {

/// One run of an experiment: what it sets beside the base options.
struct Variant {
  std::string label;
  std::string learner;
  std::string setting;
  FeedbackModel feedback;
  std::optional<double> feedback_noise = std::nullopt;  // nothing: the base options'
  std::optional<double> feedback_margin = std::nullopt;  // nothing: the base options'
  std::optional<std::string> protocol = std::nullopt;    // nothing: the base options'
  bool shuffle_labels = false;                           // the control
  std::optional<std::vector<double>> mmp_c_grid = std::nullopt;  // nothing: the base options' (C in hindsight)
  std::optional<FeatureSet> features = std::nullopt;     // nothing: the base options'
  UserModel* user = nullptr;                             // nothing: the base options'
  std::vector<UserModel*> population = {};               // the population prior (empty: none; the base's is not used)
  std::optional<std::string> pretraining = std::nullopt; // nothing: the base options'

};

inline constexpr FeedbackModel kRerank = FeedbackModel::kClickOneToReplaceTop;

/// The run, computed once per distinct run when a cache is given.
EvalResult run(const Dataset& dataset, const EvalOptions& base, const Variant& v, RunCache* cache);
/// Every number of a run, as the experiments' JSON holds it.
nlohmann::json result_json(const Variant& v, const EvalResult& r);
std::string number(double v, int precision = 3);
std::string tick_label(double v);

/// The carry-over experiment (carry_over.cpp).
ExperimentOutput carry_over_experiment(const Dataset& dataset, const EvalOptions& base, RunCache* cache);

}  // namespace coactive::experiment_detail
