#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"

namespace coactive {

/// Per-dimension standardisation of features, fitted once on a suite's candidate sets and
/// saved with every model: phi_scaled = (phi - offset) .* scale, offset the mean and scale
/// 1 / standard deviation (1 for dimensions that never vary), then clipped to [-clip, clip]
/// so that a dimension almost constant over the fitting data (an attribute pair met by one
/// candidate) cannot dominate the score of new candidates. `bound` is the largest norm of a
/// scaled feature vector of the fitting data: the C of the regret bound ||phi|| <= C (at most
/// clip * sqrt(dimensions) for any input).
struct FeatureScaling {
  static constexpr double kDefaultClip = 10.0;
  std::vector<std::string> names;
  Eigen::VectorXd offset;
  Eigen::VectorXd scale;
  double clip = kDefaultClip;  ///< standard deviations; infinity: no clipping
  double bound = 0.0;
  std::size_t samples = 0;

  /// Fits on the rows of `features` (one feature vector per row).
  /// @pre features.rows() >= 1, names.size() == features.cols()
  static FeatureScaling fit(const Eigen::MatrixXd& features, std::vector<std::string> names);
  /// @pre phi.size() == offset.size()
  Eigen::VectorXd apply(const Eigen::VectorXd& phi) const;
  Eigen::MatrixXd apply_rows(const Eigen::MatrixXd& features) const;

  nlohmann::json to_json() const;
  /// @throws InputError naming the field when the JSON is not a scaling or its names differ
  ///         from `expected_names`
  static FeatureScaling from_json(const JsonField& field, const std::vector<std::string>& expected_names);
};

}  // namespace coactive
