// Every learner by name.
#include "coactive/learning/factory.h"

#include <algorithm>

#include "coactive/core/error.h"
#include "coactive/learning/baselines.h"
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
                       "manual, geometric)");
}

}  // namespace coactive
