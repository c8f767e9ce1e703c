#pragma once
// Every learner by name: the linear learners of preference_learners.h, MMP-online (dlib's
// structural SVM) and the geometric baselines.

#include <memory>
#include <string>
#include <vector>

#include "coactive/learning/learner.h"
#include "coactive/learning/preference_learners.h"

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

}  // namespace coactive
