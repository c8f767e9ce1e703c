#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/learning/learner.h"

namespace coactive {

/// The averaged perceptron (Freund and Schapire 1999; Collins 2002) on the coactive update:
/// the same sequence of weights as TPP, w_k = w_(k-1) + phi(y_bar_k) - phi(y_t_k), but it ranks
/// by their average (1/k) sum_(j=1..k) w_j over the k updates so far, which damps the last
/// updates' noise. The average counts updates, not rounds, so the model is a function of the
/// feedback events alone (docs/learning.md).
class AveragedPerceptron : public Learner {
 public:
  explicit AveragedPerceptron(std::size_t dimensions);
  std::string name() const override { return "tpp-averaged"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<AveragedPerceptron>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent& event) override;
  /// {"w": the average, "last": the current perceptron weights, "sum": sum of w_j, "updates"}.
  nlohmann::json parameters() const override;
  /// The weights it ranks with: the average (0 before the first update).
  Eigen::VectorXd weights() const;
  Eigen::VectorXd linear_weights() const override { return weights(); }
  std::size_t updates() const { return updates_; }
  /// Restores a state saved by parameters().
  void set_state(const Eigen::VectorXd& last, const Eigen::VectorXd& sum, std::size_t updates);

 private:
  Eigen::VectorXd w_, sum_;
  std::size_t updates_ = 0;
};

/// Prior and noise of the Bayesian coactive learner.
struct BayesianPreferenceOptions {
  /// Prior variance of each weight, one per feature (w ~ N(0, diag(prior_variance))).
  Eigen::VectorXd prior_variance;
  /// Standard deviation beta of the user's judgement noise in the probit likelihood
  /// P(y_bar preferred to y_t | w) = Phi(w . (phi(y_bar) - phi(y_t)) / beta).
  double noise = 1.0;
  /// The name it reports ("bayes", "bayes-blocks" or "bayes-active").
  std::string name = "bayes";
  /// Choose the questions: present the best-scored candidate first, then the others in
  /// decreasing expected information gain of their comparison with it (presentation()).
  bool active = false;
};

/// The prior of `bayes`: every weight with variance 1 / (2 d), d features. On standardised
/// features (unit variance per dimension) two random candidates differ by |phi_a - phi_b|^2
/// of about 2 d, so a priori their score difference has the variance of the noise (beta = 1).
BayesianPreferenceOptions isotropic_prior(std::size_t dimensions);

/// The prior of `bayes-blocks`: the same total prior variance, shared equally by the feature
/// groups of `feature_groups` (one group name per feature, e.g. FeatureInfo::group), then
/// equally by the features of each group: a group of n_g features of G gets 1 / (2 d) * d / (G n_g)
/// per weight, so a small group (the arm's 27) counts as much as a large one (196 object pairs).
BayesianPreferenceOptions block_prior(const std::vector<std::string>& feature_groups);

/// A Bayesian coactive learner: a Gaussian belief N(mu, Sigma) over w, updated from each
/// feedback by assumed-density filtering (moment matching) of the probit preference likelihood
/// (Minka 2001, "Expectation propagation for approximate Bayesian inference", section 3; the
/// same step as TrueSkill's win update, Herbrich, Minka and Graepel 2007). With
/// d = phi(y_bar) - phi(y_t), m = mu . d, s^2 = beta^2 + d' Sigma d, z = m / s and
/// lambda = N(z) / Phi(z):
///   mu <- mu + (lambda / s) Sigma d,   Sigma <- Sigma - lambda (lambda + z) / s^2 (Sigma d)(Sigma d)'.
/// Scores are the posterior mean mu . phi; score_deviation gives each score's uncertainty.
class BayesianPreferenceLearner : public Learner {
 public:
  explicit BayesianPreferenceLearner(BayesianPreferenceOptions options);
  std::string name() const override { return options_.name; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<BayesianPreferenceLearner>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  /// Active: the candidate of highest mean score first, then the others by decreasing
  /// information_gain against it (ties by the seeded rule); otherwise the ranking by score.
  std::vector<std::size_t> presentation(const CandidateSet& candidates, std::uint64_t tie_seed) const override;
  /// The expected information gain, in bits, about w of the user's answer to "is candidate i
  /// better than candidate `reference`?", for every i (0 for the reference itself): the BALD
  /// criterion in closed form for the probit (Houlsby, Huszar, Ghahramani and Lengyel 2011):
  /// with f = w . d / beta ~ N(m, v), I = h(Phi(m / sqrt(v + 1))) - C / sqrt(v + C^2)
  /// exp(-m^2 / (2 (v + C^2))), C^2 = pi ln 2 / 2, h the binary entropy.
  Eigen::VectorXd information_gain(const CandidateSet& candidates, std::size_t reference) const;
  void update(const FeedbackEvent& event) override;
  /// {"w": mu, "covariance": the lower triangle of Sigma row by row, "prior_variance", "noise", "updates"}.
  nlohmann::json parameters() const override;
  /// Standard deviation of each candidate's score under the belief: sqrt(phi' Sigma phi).
  Eigen::VectorXd score_deviation(const CandidateSet& candidates) const;
  Eigen::VectorXd linear_weights() const override { return mu_; }
  const Eigen::MatrixXd* weight_covariance() const override { return &sigma_; }
  const Eigen::VectorXd& mean() const { return mu_; }
  const Eigen::MatrixXd& covariance() const { return sigma_; }
  std::size_t updates() const { return updates_; }
  const BayesianPreferenceOptions& options() const { return options_; }
  /// Restores a saved belief.
  /// @pre sizes match the prior's dimension; covariance symmetric positive semi-definite
  void set_belief(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance, std::size_t updates);

 private:
  BayesianPreferenceOptions options_;
  Eigen::VectorXd mu_;
  Eigen::MatrixXd sigma_;
  std::size_t updates_ = 0;
};

/// What a learner is made with besides its name.
struct LearnerSettings {
  double mmp_c = 1.0;  ///< MMP-online's C
  /// One group name per feature (FeatureInfo::group), for the block prior; also fixes the
  /// feature count.
  std::vector<std::string> feature_groups;
};

/// The learners of this header and TPP, which need nothing but feature vectors: tpp,
/// tpp-averaged, bayes, bayes-blocks, bayes-active.
const std::vector<std::string>& linear_learner_names();

/// A fresh learner of a name among linear_learner_names() (learning/factory.h makes the others).
/// @throws InputError naming `field` for another name
std::unique_ptr<Learner> make_linear_learner(const std::string& name, const LearnerSettings& settings,
                                             const std::string& field = "--learner");

}  // namespace coactive
