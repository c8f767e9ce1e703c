#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/features/features.h"

namespace coactive {

/// One feature's part in why a model scores candidate a above (or below) candidate b.
struct FeatureContribution {
  std::size_t index = 0;
  std::string name, meaning, unit;
  double raw_a = 0.0, raw_b = 0.0;  ///< the unscaled feature values
  double contribution = 0.0;        ///< w_i (phi'_a,i - phi'_b,i) on the scaled features
};

/// A group of features that a reader takes as one reason ("the held liquid over electronic
/// objects", "the arm's posture", ...), with its share of the score difference.
struct GroupContribution {
  std::string group;        ///< e.g. "oo.electronic-liquid", "arm", "object-orientation", "held-liquid.object-environment"
  std::string description;  ///< in words
  double contribution = 0.0;  ///< sum of its features' contributions
  std::vector<FeatureContribution> features;  ///< by decreasing |contribution|
};

/// Why a linear model ranks a above or below b: s(a) - s(b) = sum of the group contributions.
struct PreferenceExplanation {
  double score_a = 0.0, score_b = 0.0;
  /// With a Gaussian belief over w: the standard deviation of s(a) - s(b) under it.
  std::optional<double> difference_deviation;
  std::vector<GroupContribution> groups;  ///< every group with a non-zero contribution, by decreasing |contribution|
};

/// Splits w . (phi'_a - phi'_b) by the feature groups of `table` (object-object features by
/// attribute pair; the object's features into orientation and oscillation; the held-attribute
/// copies by attribute and by what they copy). `raw_*` are the unscaled features, `scaled_*`
/// what the model scores; `covariance` (optional) gives difference_deviation.
/// @pre every vector has table.size() entries
PreferenceExplanation explain_preference(const Eigen::VectorXd& w, const Eigen::VectorXd& scaled_a,
                                         const Eigen::VectorXd& scaled_b, const Eigen::VectorXd& raw_a,
                                         const Eigen::VectorXd& raw_b, const std::vector<FeatureInfo>& table,
                                         const Eigen::MatrixXd* covariance = nullptr);

class KernelPreferenceLearner;

/// Why the kernel learner (kernel_learner.h) ranks a above or below b: the part of its score
/// linear in phi split by groups as explain_preference does, and the random-feature (kernel)
/// part as one more reason, group "kernel" (how the features act together, not one by one), so
/// that the groups still sum to s(a) - s(b); difference_deviation from its belief.
/// @pre every vector has table.size() entries, the learner's feature count
PreferenceExplanation explain_kernel_preference(const KernelPreferenceLearner& learner, const Eigen::VectorXd& scaled_a,
                                                const Eigen::VectorXd& scaled_b, const Eigen::VectorXd& raw_a,
                                                const Eigen::VectorXd& raw_b, const std::vector<FeatureInfo>& table);

/// The explanation as JSON: {"a", "b", "score_a", "score_b", "difference",
/// "difference_deviation" (null without a belief), "sentences": [the strongest `groups`],
/// "groups": [{"group", "description", "contribution", "features": [{"name", "meaning",
/// "unit", "a", "b", "contribution"}]}]} (every group).
nlohmann::json explanation_to_json(const PreferenceExplanation& explanation, const std::string& a, const std::string& b,
                                   std::size_t groups = 5);

/// A sentence per group for a reader: "<description>: favours A by 1.80" (A and B named by
/// `a` and `b`), the strongest `groups` groups.
std::vector<std::string> explanation_sentences(const PreferenceExplanation& explanation, const std::string& a,
                                               const std::string& b, std::size_t groups = 5);

}  // namespace coactive
