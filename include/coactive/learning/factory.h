#pragma once
// Every learner by name: the linear learners of preference_learners.h, MMP-online (dlib's
// structural SVM) and the geometric baselines.

#include <memory>
#include <string>
#include <vector>

#include "coactive/learning/learner.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/learning/svm_rank.h"

namespace coactive {

/// The learners that learn from feedback, in the order the CLI lists them: tpp, tpp-averaged,
/// bayes, bayes-blocks, bayes-active (the block prior, choosing its questions), bayes-kernel
/// (kernel_learner.h), mmp-online.
const std::vector<std::string>& feedback_learner_names();

/// A fresh learner of a name among feedback_learner_names(), "manual" or "geometric"
/// (Oracle-svm needs labelled data and is made by its trainer).
/// @throws InputError naming `field` for another name
std::unique_ptr<Learner> make_learner(const std::string& name, const LearnerSettings& settings,
                                      const std::string& field = "--learner");

/// The learners trained once on labelled candidate sets, never from feedback: oracle-svm
/// (svm_rank.h) and oracle-forest (forest_ranking.h).
bool trained_on_labels(const std::string& name);

/// The learner `name` of trained_on_labels() trained on `training`.
std::unique_ptr<Learner> train_on_labels(const std::string& name, const std::vector<LabelledSet>& training);

/// Restores any saved model: those of load_model (learner.h) and oracle-forest's.
/// @throws InputError naming the field
std::unique_ptr<Learner> load_any_model(const JsonField& model, const std::vector<std::string>& feature_names,
                                        FeatureScaling& scaling);

}  // namespace coactive
