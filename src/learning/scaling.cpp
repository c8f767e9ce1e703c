#include "coactive/learning/scaling.h"

#include <cmath>
#include <limits>

namespace coactive {

FeatureScaling FeatureScaling::fit(const Eigen::MatrixXd& features, std::vector<std::string> names) {
  FeatureScaling scaling;
  scaling.names = std::move(names);
  scaling.samples = static_cast<std::size_t>(features.rows());
  scaling.offset = features.colwise().mean().transpose();
  scaling.scale = Eigen::VectorXd::Ones(features.cols());
  for (Eigen::Index j = 0; j < features.cols(); ++j) {
    const double variance = (features.col(j).array() - scaling.offset[j]).square().mean();
    const double deviation = std::sqrt(variance);
    if (deviation > 1e-12 * std::max(1.0, std::abs(scaling.offset[j]))) scaling.scale[j] = 1.0 / deviation;
  }
  scaling.bound = scaling.apply_rows(features).rowwise().norm().maxCoeff();
  return scaling;
}

Eigen::VectorXd FeatureScaling::apply(const Eigen::VectorXd& phi) const {
  return ((phi - offset).array() * scale.array()).cwiseMax(-clip).cwiseMin(clip).matrix();
}

Eigen::MatrixXd FeatureScaling::apply_rows(const Eigen::MatrixXd& features) const {
  return ((features.rowwise() - offset.transpose()).array().rowwise() * scale.transpose().array())
      .cwiseMax(-clip)
      .cwiseMin(clip)
      .matrix();
}

nlohmann::json FeatureScaling::to_json() const {
  return {{"kind", "standardise"},
          {"names", names},
          {"offset", std::vector<double>(offset.data(), offset.data() + offset.size())},
          {"scale", std::vector<double>(scale.data(), scale.data() + scale.size())},
          {"clip", std::isfinite(clip) ? nlohmann::json(clip) : nlohmann::json(nullptr)},
          {"bound", bound},
          {"samples", samples}};
}

FeatureScaling FeatureScaling::from_json(const JsonField& field, const std::vector<std::string>& expected_names) {
  field.allow_only({"kind", "names", "offset", "scale", "clip", "bound", "samples"});
  if (field.at("kind").as_string() != "standardise") field.at("kind").fail("expected \"standardise\"");
  FeatureScaling scaling;
  scaling.names = field.at("names").as_string_array();
  if (scaling.names != expected_names)
    field.at("names").fail("the feature names differ from this build's feature table (other vocabulary or version)");
  const auto offset = field.at("offset").as_number_array();
  const auto scale = field.at("scale").as_number_array();
  if (offset.size() != expected_names.size()) field.at("offset").fail("expected one value per feature");
  if (scale.size() != expected_names.size()) field.at("scale").fail("expected one value per feature");
  scaling.offset = Eigen::Map<const Eigen::VectorXd>(offset.data(), static_cast<Eigen::Index>(offset.size()));
  scaling.scale = Eigen::Map<const Eigen::VectorXd>(scale.data(), static_cast<Eigen::Index>(scale.size()));
  for (std::size_t j = 0; j < scale.size(); ++j)
    if (!(scale[j] > 0.0)) field.at("scale").at(j).fail("scale factors must be positive");
  // Files written before clipping existed have no "clip": they are read unclipped, as written.
  scaling.clip = std::numeric_limits<double>::infinity();
  if (const auto clip = field.find("clip"); clip && !clip->value().is_null()) scaling.clip = clip->as_positive_number();
  scaling.bound = field.at("bound").as_number();
  const double samples = field.at("samples").as_number();
  if (samples < 0 || samples > 1e15 || samples != std::floor(samples)) field.at("samples").fail("expected a count");
  scaling.samples = static_cast<std::size_t>(samples);
  return scaling;
}

}  // namespace coactive
