#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/learning/learner.h"
#include "coactive/learning/preference_learners.h"

namespace coactive {

/// The random Fourier features of a Gaussian (RBF) kernel (Rahimi and Recht 2007, "Random
/// features for large-scale kernel machines"): z(phi) = sqrt(2 variance / D) cos(Omega phi + b),
/// with the D rows of Omega drawn from N(0, I / length_scale^2) and b uniform in [0, 2 pi), so
/// that z(a) . z(b) approximates variance * exp(-|a - b|^2 / (2 length_scale^2)). Drawn from a
/// seed, so a saved model keeps only (seed, D, length_scale, variance).
struct RandomFourierFeatures {
  std::size_t count = 512;       ///< D
  double length_scale = 0.0;     ///< 0: sqrt(d) for d input features (see kernel_prior)
  double variance = 1.0;         ///< the kernel's amplitude
  std::uint64_t seed = 0x6b65726e656cULL;

  /// Omega and b for `dimensions` inputs (the same for the same fields).
  void draw(std::size_t dimensions, Eigen::MatrixXd& omega, Eigen::VectorXd& phase) const;
};

/// A Bayesian coactive learner whose score is not linear in phi: the belief of
/// BayesianPreferenceLearner over the weights of [phi, z(phi)], phi's weights with the block
/// prior of `bayes-blocks` and z's (random Fourier features of an RBF kernel) with variance
/// 1 each, so that the score is a sample of a Gaussian process with the kernel
/// k(a, b) = a' diag(block prior) b + variance exp(-|a - b|^2 / (2 l^2)) (Chu and Ghahramani
/// 2005, "Preference learning with Gaussian processes", in weight space). The update is the
/// same assumed-density step. Named `bayes-kernel`.
class KernelPreferenceLearner : public Learner {
 public:
  KernelPreferenceLearner(const std::vector<std::string>& feature_groups, RandomFourierFeatures features);
  std::string name() const override { return "bayes-kernel"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<KernelPreferenceLearner>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent& event) override;
  /// {"features": {"count", "length_scale", "variance", "seed"}, "belief": the belief's parameters}.
  nlohmann::json parameters() const override;
  /// Standard deviation of each candidate's score under the belief.
  Eigen::VectorXd score_deviation(const CandidateSet& candidates) const;
  /// [phi, z(phi)] for every row of `phi`.
  Eigen::MatrixXd expand(const Eigen::MatrixXd& phi) const;
  const BayesianPreferenceLearner& belief() const { return belief_; }
  BayesianPreferenceLearner& belief() { return belief_; }
  const RandomFourierFeatures& random_features() const { return features_; }

 private:
  RandomFourierFeatures features_;
  Eigen::MatrixXd omega_;
  Eigen::VectorXd phase_;
  BayesianPreferenceLearner belief_;
};

}  // namespace coactive
