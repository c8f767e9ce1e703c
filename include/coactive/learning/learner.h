#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"
#include "coactive/learning/scaling.h"

namespace coactive {

// The context a candidate set may point to. Only the baselines that rank from geometry
// (learning/baselines.h) look into them; the learners of this header need the features alone.
struct Trajectory;
struct Scene;
class CollisionWorld;

/// A candidate set of one context x as the learners see it: the scaled features of every
/// candidate (one row each) and, for the rankers that look at geometry (the Manual and
/// Geometric baselines), the trajectories and their scene. A learner of this header uses phi
/// alone, so a program that only has feature vectors leaves the pointers null.
struct CandidateSet {
  std::string context;  ///< task or scenario id
  Eigen::MatrixXd phi;  ///< scaled features, one row per candidate
  const std::vector<Trajectory>* trajectories = nullptr;
  const Scene* scene = nullptr;  ///< the context x (needed by the Manual ranking)
  const CollisionWorld* world = nullptr;  ///< the scene's collision world (mesh bounds for the Manual ranking)
};

/// One piece of coactive feedback: in `context`, the robot presented `top` (its highest ranked
/// candidate) and the user answered with `feedback`, a trajectory they prefer.
struct FeedbackEvent {
  std::string context;
  Eigen::VectorXd phi_top;       ///< scaled features of y_t
  Eigen::VectorXd phi_feedback;  ///< scaled features of y_bar_t
  std::string kind;              ///< the feedback model that produced it (e.g. "click-one-to-replace-top")
  /// Scaled features of every candidate presented in the context, one row each, when known
  /// (MMP-online uses them as the output space of its structural SVM; TPP does not need them).
  std::shared_ptr<const Eigen::MatrixXd> candidates;
};

/// A feedback event as JSON: {"context", "kind", "phi_top": [..], "phi_feedback": [..],
/// "candidates": [[..], ..] (when known)}.
nlohmann::json feedback_event_to_json(const FeedbackEvent& event);
/// Reads feedback_event_to_json's format; every vector must have `dimensions` entries.
/// @throws InputError naming the field
FeedbackEvent feedback_event_from_json(const JsonField& field, std::size_t dimensions);

/// A ranking function over candidate trajectories, possibly learning from feedback.
class Learner {
 public:
  virtual ~Learner() = default;
  virtual std::string name() const = 0;
  /// Score of every candidate (higher is better).
  virtual Eigen::VectorXd score(const CandidateSet& candidates) const = 0;
  /// The order in which the candidates are shown to the user, the top (the trajectory the
  /// robot proposes) first. By default the ranking by score (ties by the seeded rule of
  /// rank_by_score); a learner that chooses its questions keeps the best-scored first and may
  /// order the others by what their comparison with it would tell.
  virtual std::vector<std::size_t> presentation(const CandidateSet& candidates, std::uint64_t tie_seed) const;
  /// Learns from one feedback event (no-op for learners that do not learn).
  virtual void update(const FeedbackEvent& event) = 0;
  /// Learns from a stored sequence of feedback events, in order (by default one update each).
  virtual void pretrain(const std::vector<FeedbackEvent>& events) {
    for (const FeedbackEvent& event : events) update(event);
  }
  /// The model's parameters, for saving (see save_model).
  virtual nlohmann::json parameters() const = 0;
  /// The weights w of a score linear in phi (w . phi: TPP, the averaged perceptron's average,
  /// the Bayesian learner's mean, MMP-online, Oracle-svm, saved linear rankings); empty for a
  /// ranker that is not linear in phi (the geometric baselines).
  virtual Eigen::VectorXd linear_weights() const { return {}; }
  /// The covariance of a Gaussian belief over those weights (the Bayesian learner); null for
  /// a learner that keeps no belief.
  virtual const Eigen::MatrixXd* weight_covariance() const { return nullptr; }
  /// An independent copy with the same state (it learns on from where this one is).
  virtual std::unique_ptr<Learner> clone() const = 0;
};

/// The Trajectory Preference Perceptron (paper, Algorithm 1): w starts at 0 and after each
/// feedback w <- w + phi(x, y_bar) - phi(x, y_t), the same update for the w_O and w_E blocks
/// (which are contiguous parts of w). Scores are w . phi.
class TrajectoryPreferencePerceptron : public Learner {
 public:
  explicit TrajectoryPreferencePerceptron(std::size_t dimensions);
  std::string name() const override { return "tpp"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<TrajectoryPreferencePerceptron>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent& event) override;
  nlohmann::json parameters() const override;
  Eigen::VectorXd linear_weights() const override { return w_; }
  const Eigen::VectorXd& weights() const { return w_; }
  void set_weights(const Eigen::VectorXd& w) { w_ = w; }
  std::size_t updates() const { return updates_; }

 private:
  Eigen::VectorXd w_;
  std::size_t updates_ = 0;
};

/// A linear ranking restored from a saved MMP-online or Oracle-svm model: w . phi. Their files
/// keep the weights but not the training sets, so it ranks and does not learn on (update()
/// does nothing); name() is the saved learner's.
class SavedLinearRanking : public Learner {
 public:
  SavedLinearRanking(std::string learner, Eigen::VectorXd w, nlohmann::json parameters);
  std::string name() const override { return learner_; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<SavedLinearRanking>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override { return candidates.phi * w_; }
  void update(const FeedbackEvent&) override {}
  nlohmann::json parameters() const override { return parameters_; }
  Eigen::VectorXd linear_weights() const override { return w_; }
  const Eigen::VectorXd& weights() const { return w_; }

 private:
  std::string learner_;
  Eigen::VectorXd w_;
  nlohmann::json parameters_;
};

/// A saved model: format version, learner name, its parameters and the feature scaling.
nlohmann::json save_model(const Learner& learner, const FeatureScaling& scaling);

/// Restores a TPP model saved by save_model; the scaling must match `feature_names`.
/// @throws InputError naming the field for another format version, learner or feature layout
std::unique_ptr<TrajectoryPreferencePerceptron> load_tpp_model(const JsonField& model,
                                                              const std::vector<std::string>& feature_names,
                                                              FeatureScaling& scaling);

/// Restores any model save_model writes: a TPP (which learns on), or an MMP-online or
/// Oracle-svm model as a SavedLinearRanking. Checks as load_tpp_model.
/// @throws InputError naming the field
std::unique_ptr<Learner> load_model(const JsonField& model, const std::vector<std::string>& feature_names,
                                    FeatureScaling& scaling);

/// The checks every saved model passes: its format, version, learner (one of `learners`) and
/// scaling (of `feature_names`, read into `scaling`); returns the learner's name.
/// @throws InputError naming the field
std::string read_model_header(const JsonField& model, const std::vector<std::string>& feature_names,
                              FeatureScaling& scaling, const std::vector<std::string>& learners);

inline constexpr int kModelFormatVersion = 1;

}  // namespace coactive
