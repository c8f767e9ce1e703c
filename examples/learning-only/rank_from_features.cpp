// Learning from feature vectors alone, linked against coactive::learning_core (no robot,
// collision, planning or SVM library): a simulated person who prefers candidates with a small
// first feature teaches a Bayesian learner and TPP by coactive feedback, and the program
// prints how well each ranks a fresh candidate set and writes the Bayesian model.
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/learning/scaling.h"

namespace {

// A candidate set of `count` feature vectors of `dimensions` values drawn from `rng`.
Eigen::MatrixXd random_candidates(std::mt19937_64& rng, Eigen::Index count, Eigen::Index dimensions) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd phi(count, dimensions);
  for (Eigen::Index r = 0; r < count; ++r)
    for (Eigen::Index c = 0; c < dimensions; ++c) phi(r, c) = normal(rng);
  return phi;
}

// The person's judgement: lower first feature and higher second feature are better.
std::vector<double> judge(const Eigen::MatrixXd& phi) {
  std::vector<double> out;
  for (Eigen::Index r = 0; r < phi.rows(); ++r) out.push_back(-phi(r, 0) + 0.5 * phi(r, 1));
  return out;
}

}  // namespace

int main() {
  constexpr Eigen::Index kDimensions = 8, kCandidates = 30;
  std::mt19937_64 rng(7);
  const std::vector<std::string> groups(kDimensions, "all");
  coactive::LearnerSettings settings;
  settings.feature_groups = groups;
  for (const std::string name : {"tpp", "bayes"}) {
    std::unique_ptr<coactive::Learner> learner = coactive::make_linear_learner(name, settings);
    for (int round = 0; round < 15; ++round) {
      const Eigen::MatrixXd phi = random_candidates(rng, kCandidates, kDimensions);
      coactive::CandidateSet set{"round " + std::to_string(round), phi};
      const std::vector<std::size_t> order = learner->presentation(set, static_cast<std::uint64_t>(round));
      // Coactive feedback: the first candidate of the ranking the person prefers to the top.
      const std::vector<double> u = judge(phi);
      for (std::size_t i = 1; i < order.size(); ++i)
        if (u[order[i]] > u[order.front()]) {
          learner->update({set.context, phi.row(static_cast<Eigen::Index>(order.front())).transpose(),
                           phi.row(static_cast<Eigen::Index>(order[i])).transpose(), "click-one-to-replace-top", nullptr});
          break;
        }
    }
    const Eigen::MatrixXd fresh = random_candidates(rng, kCandidates, kDimensions);
    const coactive::CandidateSet test{"fresh", fresh};
    const auto order = coactive::rank_by_score(learner->score(test), 0);
    std::cout << name << ": nDCG@1 on a fresh set " << coactive::ndcg_at_k(order, judge(fresh), 1) << "\n";
    if (name == std::string("bayes")) {
      std::vector<std::string> names;
      for (Eigen::Index c = 0; c < kDimensions; ++c) names.push_back("f" + std::to_string(c));
      const coactive::FeatureScaling scaling = coactive::FeatureScaling::fit(fresh, names);
      std::cout << "model: " << coactive::save_model(*learner, scaling).dump().substr(0, 60) << "...\n";
    }
  }
  return 0;
}
