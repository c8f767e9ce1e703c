#pragma once
// The paper's two baselines that rank from the trajectories' geometry, not from features: they
// need the candidate set's trajectories and scene (and, for meshes, its collision world).

#include <memory>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/learning/learner.h"

namespace coactive {

/// The paper's Geometric baseline as a ranking: shorter joint-space paths first, independent
/// of the task. It does not learn.
class GeometricRanker : public Learner {
 public:
  std::string name() const override { return "geometric"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<GeometricRanker>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent&) override {}
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
};

/// The paper's Manual baseline: a fixed, hand-written score from the preferences the paper
/// describes (docs/learning.md), computed from the trajectories' geometry, never tuned to any
/// labels. It does not learn.
class ManualRanker : public Learner {
 public:
  std::string name() const override { return "manual"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<ManualRanker>(*this); }
  /// @pre candidates.scene and candidates.trajectories are set
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent&) override {}
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
};

}  // namespace coactive
