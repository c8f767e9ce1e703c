#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/scene.h"
#include "coactive/features/features.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// Which features a learner sees (docs/features.md, *Feature sets*).
enum class FeatureSet {
  /// The paper's phi = [phi_O; phi_E], 4 M^2 + 75 dimensions: what reproduces the paper.
  kPaper,
  /// The paper's phi, then three motion features (joint-space and object path length,
  /// duration), then phi_E and the motion features again once per attribute of the vocabulary,
  /// each copy multiplied by whether the held object has that attribute. One linear score can
  /// then weigh, say, tilt for a liquid and not for a knife: a shared weight plus one deviation
  /// per held attribute. 4 M^2 + 78 (M + 1) dimensions.
  kTaskConditioned,
};

/// "paper" or "task-conditioned".
/// @throws InputError naming `field` for another name
FeatureSet parse_feature_set(const std::string& name, const std::string& field = "--features");
const char* feature_set_name(FeatureSet set);

/// The dimension table of a feature set (the paper's is feature_table(vocabulary)). Groups of
/// the added features: "motion" and "held-<attribute>".
std::vector<FeatureInfo> feature_table(const AttributeVocabulary& vocabulary, FeatureSet set);

/// Rows of the feature set from rows of the paper's phi (one per trajectory, in order), for
/// candidates of `scene` (whose held object's attributes condition the copies). kPaper returns
/// the rows unchanged.
/// @pre paper_rows.rows() == trajectories.size(), paper_rows.cols() == the paper's dimension count
Eigen::MatrixXd extend_features(const Eigen::MatrixXd& paper_rows, const Scene& scene,
                                const std::vector<Trajectory>& trajectories, FeatureSet set);

/// The feature set whose names are `names` (a model's scaling names), if any.
std::optional<FeatureSet> feature_set_of(const std::vector<std::string>& names, const AttributeVocabulary& vocabulary);

/// The names of a feature set's dimensions, in order (feature_table's `name`s).
std::vector<std::string> feature_names(const AttributeVocabulary& vocabulary, FeatureSet set = FeatureSet::kPaper);

/// The feature set of a saved model (save_model's document): the one whose names its scaling
/// has; the paper's when it has none of them or no readable names (load_model then names the
/// mismatch).
FeatureSet feature_set_of_model(const nlohmann::json& model, const AttributeVocabulary& vocabulary);

}  // namespace coactive
