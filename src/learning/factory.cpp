// Every learner by name.
#include "coactive/learning/factory.h"

#include <algorithm>

#include "coactive/core/error.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/forest_ranking.h"
#include "coactive/learning/kernel_learner.h"
#include "coactive/learning/mmp.h"

namespace coactive {

const std::vector<std::string>& feedback_learner_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out = linear_learner_names();
    out.push_back("bayes-kernel");
    out.push_back("mmp-online");
    return out;
  }();
  return names;
}

std::unique_ptr<Learner> make_learner(const std::string& name, const LearnerSettings& settings, const std::string& field) {
  const auto& linear = linear_learner_names();
  if (std::find(linear.begin(), linear.end(), name) != linear.end()) return make_linear_learner(name, settings, field);
  if (name == "bayes-kernel") return std::make_unique<KernelPreferenceLearner>(settings.feature_groups, RandomFourierFeatures{});
  if (name == "mmp-online") return std::make_unique<MaxMarginPlanning>(settings.feature_groups.size(), settings.mmp_c);
  if (name == "geometric") return std::make_unique<GeometricRanker>();
  if (name == "manual") return std::make_unique<ManualRanker>();
  throw InputError("", field,
                   "unknown learner '" + name +
                       "' (available: tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, oracle-svm, "
                       "oracle-forest, manual, geometric)");
}

bool trained_on_labels(const std::string& name) { return name == "oracle-svm" || name == "oracle-forest"; }

std::unique_ptr<Learner> train_on_labels(const std::string& name, const std::vector<LabelledSet>& training) {
  if (name == "oracle-forest") return std::make_unique<OracleForest>(training);
  if (name == "oracle-svm") return std::make_unique<OracleSvm>(training);
  throw InputError("", "--learner", "'" + name + "' is not trained on labels (oracle-svm, oracle-forest)");
}

std::unique_ptr<Learner> load_any_model(const JsonField& model, const std::vector<std::string>& feature_names,
                                        FeatureScaling& scaling) {
  if (model.has("learner") && model.at("learner").value() == "oracle-forest") {
    read_model_header(model, feature_names, scaling, {"oracle-forest"});
    return OracleForest::from_parameters(model.at("parameters"), feature_names.size());
  }
  return load_model(model, feature_names, scaling);
}

}  // namespace coactive
