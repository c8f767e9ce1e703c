#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "coactive/learning/learner.h"

namespace coactive {

/// The paper's MMP-online baseline (Algorithm 2): after every feedback a structural SVM
/// (maximum margin planning) is retrained from scratch on all feedback so far, each y_bar
/// treated as the optimal trajectory of its context:
///
///   minimise 0.5 |w|^2 + C (1/N) sum_i max_y [ L(y_bar_i, y) + w . phi(y) - w . phi(y_bar_i) ]
///
/// with L(a, b) = |phi(a) - phi(b)|_2 and y ranging over the context's presented candidates,
/// y_t and y_bar_i (dlib's structural_svm_problem solved by its OCA cutting-plane solver).
/// Scores are w . phi.
class MaxMarginPlanning : public Learner {
 public:
  /// @param c the structural SVM's regularisation constant
  /// @param epsilon the solver's stopping tolerance on the risk, relative to the mean over the
  ///        training events of their largest loss L(y_bar, y)
  MaxMarginPlanning(std::size_t dimensions, double c, double epsilon = 1e-3);
  std::string name() const override { return "mmp-online"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<MaxMarginPlanning>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override { return candidates.phi * w_; }
  /// Adds the event to the training set and retrains.
  void update(const FeedbackEvent& event) override;
  /// Adds every event, then retrains once (the same model as updating one by one would end with).
  void pretrain(const std::vector<FeedbackEvent>& events) override;
  /// While deferred, update() only records the event; retraining waits for the next call to
  /// set_deferred(false) (used to bound the cost of long pre-training loops).
  void set_deferred(bool deferred);
  nlohmann::json parameters() const override;
  Eigen::VectorXd linear_weights() const override { return w_; }
  const Eigen::VectorXd& weights() const { return w_; }
  double c() const { return c_; }
  std::size_t samples() const { return samples_.size(); }

 private:
  struct Sample {
    std::shared_ptr<const Eigen::MatrixXd> candidates;  ///< presented candidates (may be null)
    Eigen::VectorXd top;    ///< phi(y_t)
    Eigen::VectorXd truth;  ///< phi(y_bar)
    Eigen::VectorXd loss;   ///< L(y_bar, y): the candidates' rows, then y_t, then y_bar (0)
  };
  void add(const FeedbackEvent& event);
  void retrain();

  Eigen::VectorXd w_;
  double c_;
  double epsilon_;
  bool deferred_ = false;
  bool stale_ = false;
  std::vector<Sample> samples_;
};

}  // namespace coactive
