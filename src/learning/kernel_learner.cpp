// The kernel (random Fourier feature) Bayesian coactive learner. Touches only feature vectors.
#include "coactive/learning/kernel_learner.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "coactive/core/random.h"

namespace coactive {

namespace {
BayesianPreferenceOptions expanded_prior(const std::vector<std::string>& feature_groups,
                                         const RandomFourierFeatures& features) {
  BayesianPreferenceOptions options = block_prior(feature_groups);
  const Eigen::Index d = options.prior_variance.size();
  options.prior_variance.conservativeResize(d + static_cast<Eigen::Index>(features.count));
  options.prior_variance.tail(static_cast<Eigen::Index>(features.count)).setOnes();
  options.name = "bayes-kernel";
  return options;
}

RandomFourierFeatures resolved(RandomFourierFeatures features, std::size_t dimensions) {
  if (features.count == 0) throw std::invalid_argument("bayes-kernel: at least one random feature");
  if (features.length_scale == 0.0) features.length_scale = std::sqrt(static_cast<double>(std::max<std::size_t>(1, dimensions)));
  if (!(features.length_scale > 0.0) || !std::isfinite(features.length_scale))
    throw std::invalid_argument("bayes-kernel: the length scale must be a positive number");
  if (!(features.variance > 0.0) || !std::isfinite(features.variance))
    throw std::invalid_argument("bayes-kernel: the kernel variance must be a positive number");
  return features;
}
}  // namespace

void RandomFourierFeatures::draw(std::size_t dimensions, Eigen::MatrixXd& omega, Eigen::VectorXd& phase) const {
  Rng rng(seed);
  omega.resize(static_cast<Eigen::Index>(count), static_cast<Eigen::Index>(dimensions));
  phase.resize(static_cast<Eigen::Index>(count));
  for (Eigen::Index r = 0; r < omega.rows(); ++r) {
    for (Eigen::Index c = 0; c < omega.cols(); ++c) omega(r, c) = standard_normal(rng) / length_scale;
    phase[r] = uniform(rng, 0.0, 2.0 * std::numbers::pi);
  }
}

KernelPreferenceLearner::KernelPreferenceLearner(const std::vector<std::string>& feature_groups,
                                                 RandomFourierFeatures features)
    : features_(resolved(features, feature_groups.size())), belief_(expanded_prior(feature_groups, features_)) {
  features_.draw(feature_groups.size(), omega_, phase_);
}

Eigen::MatrixXd KernelPreferenceLearner::expand(const Eigen::MatrixXd& phi) const {
  if (phi.cols() != omega_.cols())
    throw std::invalid_argument("bayes-kernel: " + std::to_string(phi.cols()) + " features, the model " +
                                std::to_string(omega_.cols()));
  Eigen::MatrixXd out(phi.rows(), phi.cols() + omega_.rows());
  out.leftCols(phi.cols()) = phi;
  const double amplitude = std::sqrt(2.0 * features_.variance / static_cast<double>(features_.count));
  Eigen::MatrixXd projected = phi * omega_.transpose();
  projected.rowwise() += phase_.transpose();
  out.rightCols(omega_.rows()) = amplitude * projected.array().cos().matrix();
  return out;
}

Eigen::VectorXd KernelPreferenceLearner::score(const CandidateSet& candidates) const {
  return expand(candidates.phi) * belief_.mean();
}

Eigen::VectorXd KernelPreferenceLearner::score_deviation(const CandidateSet& candidates) const {
  CandidateSet expanded;
  expanded.phi = expand(candidates.phi);
  return belief_.score_deviation(expanded);
}

void KernelPreferenceLearner::update(const FeedbackEvent& event) {
  FeedbackEvent expanded;
  expanded.context = event.context;
  expanded.kind = event.kind;
  expanded.phi_top = expand(event.phi_top.transpose()).row(0).transpose();
  expanded.phi_feedback = expand(event.phi_feedback.transpose()).row(0).transpose();
  belief_.update(expanded);
}

nlohmann::json KernelPreferenceLearner::parameters() const {
  return {{"features",
           {{"count", features_.count},
            {"length_scale", features_.length_scale},
            {"variance", features_.variance},
            {"seed", features_.seed}}},
          {"belief", belief_.parameters()}};
}

}  // namespace coactive
