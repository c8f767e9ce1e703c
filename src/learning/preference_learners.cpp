// The learners beside TPP that learn from coactive feedback: the averaged perceptron and the
// Bayesian (assumed-density) preference learner, and the factory that makes any learner by
// name. Touches only feature vectors: no scene, planner or collision world.
#include "coactive/learning/preference_learners.h"

#include <cmath>
#include <map>
#include <stdexcept>

#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/learning/metrics.h"

namespace coactive {

namespace {
std::vector<double> to_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

void check_event(const FeedbackEvent& event, Eigen::Index dimensions, const char* learner) {
  if (event.phi_top.size() != dimensions || event.phi_feedback.size() != dimensions)
    throw std::invalid_argument(std::string(learner) + ": the event has " + std::to_string(event.phi_top.size()) +
                                " features, the model " + std::to_string(dimensions));
}

/// lambda(z) = N(z) / Phi(z), the probit's inverse Mills ratio, accurate for very negative z
/// (where Phi underflows: there lambda ~ -z + 1 / -z, from the continued fraction).
double inverse_mills(double z) {
  if (z < -30.0) {
    const double x = -z;
    return x / (1.0 - 1.0 / (x * x) + 3.0 / (x * x * x * x));
  }
  constexpr double kInvSqrt2Pi = 0.3989422804014327;
  const double density = kInvSqrt2Pi * std::exp(-0.5 * z * z);
  const double cumulative = 0.5 * std::erfc(-z / std::sqrt(2.0));
  return density / cumulative;
}
}  // namespace

AveragedPerceptron::AveragedPerceptron(std::size_t dimensions)
    : w_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dimensions))),
      sum_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dimensions))) {}

Eigen::VectorXd AveragedPerceptron::weights() const {
  return updates_ == 0 ? sum_ : Eigen::VectorXd(sum_ / static_cast<double>(updates_));
}

Eigen::VectorXd AveragedPerceptron::score(const CandidateSet& candidates) const { return candidates.phi * weights(); }

void AveragedPerceptron::update(const FeedbackEvent& event) {
  check_event(event, w_.size(), "tpp-averaged");
  w_ += event.phi_feedback - event.phi_top;
  sum_ += w_;
  ++updates_;
}

nlohmann::json AveragedPerceptron::parameters() const {
  return {{"w", to_vector(weights())}, {"last", to_vector(w_)}, {"sum", to_vector(sum_)}, {"updates", updates_}};
}

void AveragedPerceptron::set_state(const Eigen::VectorXd& last, const Eigen::VectorXd& sum, std::size_t updates) {
  if (last.size() != w_.size() || sum.size() != w_.size())
    throw std::invalid_argument("tpp-averaged: the state has another feature count");
  w_ = last;
  sum_ = sum;
  updates_ = updates;
}

BayesianPreferenceOptions isotropic_prior(std::size_t dimensions) {
  BayesianPreferenceOptions options;
  const double d = static_cast<double>(std::max<std::size_t>(1, dimensions));
  options.prior_variance = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(dimensions), 1.0 / (2.0 * d));
  options.name = "bayes";
  return options;
}

BayesianPreferenceOptions block_prior(const std::vector<std::string>& feature_groups) {
  BayesianPreferenceOptions options;
  std::map<std::string, std::size_t> sizes;
  for (const std::string& group : feature_groups) ++sizes[group];
  const double d = static_cast<double>(std::max<std::size_t>(1, feature_groups.size()));
  const double groups = static_cast<double>(std::max<std::size_t>(1, sizes.size()));
  options.prior_variance.resize(static_cast<Eigen::Index>(feature_groups.size()));
  for (std::size_t i = 0; i < feature_groups.size(); ++i)
    options.prior_variance[static_cast<Eigen::Index>(i)] =
        1.0 / (2.0 * d) * d / (groups * static_cast<double>(sizes[feature_groups[i]]));
  options.name = "bayes-blocks";
  return options;
}

BayesianPreferenceLearner::BayesianPreferenceLearner(BayesianPreferenceOptions options) : options_(std::move(options)) {
  if (!(options_.noise > 0.0) || !std::isfinite(options_.noise))
    throw std::invalid_argument("bayes: the noise must be a positive number");
  if (!(options_.prior_variance.array() > 0.0).all() || !options_.prior_variance.allFinite())
    throw std::invalid_argument("bayes: every prior variance must be a positive number");
  mu_ = Eigen::VectorXd::Zero(options_.prior_variance.size());
  sigma_ = options_.prior_variance.asDiagonal();
}

Eigen::VectorXd BayesianPreferenceLearner::score(const CandidateSet& candidates) const { return candidates.phi * mu_; }

Eigen::VectorXd BayesianPreferenceLearner::score_deviation(const CandidateSet& candidates) const {
  const Eigen::MatrixXd projected = candidates.phi * sigma_;
  return (projected.array() * candidates.phi.array()).rowwise().sum().max(0.0).sqrt();
}

Eigen::VectorXd BayesianPreferenceLearner::information_gain(const CandidateSet& candidates, std::size_t reference) const {
  const Eigen::Index n = candidates.phi.rows();
  Eigen::VectorXd gain = Eigen::VectorXd::Zero(n);
  if (static_cast<Eigen::Index>(reference) >= n) return gain;
  const Eigen::MatrixXd d = candidates.phi.rowwise() - candidates.phi.row(static_cast<Eigen::Index>(reference));
  const Eigen::VectorXd m = d * mu_ / options_.noise;
  const Eigen::VectorXd v = ((d * sigma_).array() * d.array()).rowwise().sum().max(0.0) / (options_.noise * options_.noise);
  const double c2 = M_PI * std::log(2.0) / 2.0;
  auto entropy = [](double p) {
    if (p <= 0.0 || p >= 1.0) return 0.0;
    return -p * std::log2(p) - (1.0 - p) * std::log2(1.0 - p);
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i == static_cast<Eigen::Index>(reference)) continue;
    const double p = 0.5 * std::erfc(-(m[i] / std::sqrt(v[i] + 1.0)) / std::sqrt(2.0));
    const double expected = std::sqrt(c2 / (v[i] + c2)) * std::exp(-m[i] * m[i] / (2.0 * (v[i] + c2)));
    gain[i] = std::max(0.0, entropy(p) - expected);
  }
  return gain;
}

std::vector<std::size_t> BayesianPreferenceLearner::presentation(const CandidateSet& candidates,
                                                                 std::uint64_t tie_seed) const {
  std::vector<std::size_t> order = rank_by_score(score(candidates), tie_seed);
  if (!options_.active || order.size() < 3) return order;
  const Eigen::VectorXd gain = information_gain(candidates, order.front());
  Eigen::VectorXd rest(static_cast<Eigen::Index>(order.size() - 1));
  for (std::size_t r = 1; r < order.size(); ++r) rest[static_cast<Eigen::Index>(r - 1)] = gain[static_cast<Eigen::Index>(order[r])];
  const std::vector<std::size_t> by_gain = rank_by_score(rest, derive_seed(tie_seed, 0xba1dULL));
  std::vector<std::size_t> out = {order.front()};
  for (const std::size_t k : by_gain) out.push_back(order[k + 1]);
  return out;
}

void BayesianPreferenceLearner::update(const FeedbackEvent& event) {
  check_event(event, mu_.size(), options_.name.c_str());
  const Eigen::VectorXd d = event.phi_feedback - event.phi_top;
  const Eigen::VectorXd sd = sigma_ * d;
  const double variance = std::max(0.0, d.dot(sd));
  const double s = std::sqrt(options_.noise * options_.noise + variance);
  const double z = mu_.dot(d) / s;
  const double lambda = inverse_mills(z);
  mu_ += (lambda / s) * sd;
  // lambda (lambda + z) lies in (0, 1): the variance along d shrinks but stays positive.
  const double shrink = lambda * (lambda + z) / (s * s);
  // On the lower triangle, mirrored: the covariance stays exactly symmetric, as a model file
  // (its lower triangle) restores it, so a restored belief scores bit for bit alike.
  sigma_.selfadjointView<Eigen::Lower>().rankUpdate(sd, -shrink);
  sigma_.triangularView<Eigen::StrictlyUpper>() = sigma_.transpose();
  ++updates_;
}

nlohmann::json BayesianPreferenceLearner::parameters() const {
  std::vector<double> lower;
  const Eigen::Index n = sigma_.rows();
  lower.reserve(static_cast<std::size_t>(n * (n + 1) / 2));
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c <= r; ++c) lower.push_back(sigma_(r, c));
  return {{"w", to_vector(mu_)},
          {"covariance", lower},
          {"prior_variance", to_vector(options_.prior_variance)},
          {"noise", options_.noise},
          {"updates", updates_}};
}

void BayesianPreferenceLearner::set_belief(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance,
                                           std::size_t updates) {
  if (mean.size() != mu_.size() || covariance.rows() != mu_.size() || covariance.cols() != mu_.size())
    throw std::invalid_argument(options_.name + ": the belief has another feature count");
  mu_ = mean;
  sigma_ = covariance;
  updates_ = updates;
}

const std::vector<std::string>& linear_learner_names() {
  static const std::vector<std::string> names = {"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active"};
  return names;
}

std::unique_ptr<Learner> make_linear_learner(const std::string& name, const LearnerSettings& settings, const std::string& field) {
  const std::size_t dimensions = settings.feature_groups.size();
  if (name == "tpp") return std::make_unique<TrajectoryPreferencePerceptron>(dimensions);
  if (name == "tpp-averaged") return std::make_unique<AveragedPerceptron>(dimensions);
  if (name == "bayes") return std::make_unique<BayesianPreferenceLearner>(isotropic_prior(dimensions));
  if (name == "bayes-blocks") return std::make_unique<BayesianPreferenceLearner>(block_prior(settings.feature_groups));
  if (name == "bayes-active") {
    BayesianPreferenceOptions options = block_prior(settings.feature_groups);
    options.name = "bayes-active";
    options.active = true;
    return std::make_unique<BayesianPreferenceLearner>(options);
  }
  throw InputError("", field, "unknown learner '" + name + "' (available: tpp, tpp-averaged, bayes, bayes-blocks, bayes-active)");
}

}  // namespace coactive
