#pragma once

#include <vector>

#include <Eigen/Core>

#include "coactive/learning/learner.h"

namespace coactive {

/// One query of a ranking problem: the feature vectors of its candidates and their labels.
struct LabelledSet {
  Eigen::MatrixXd phi;          ///< one row per candidate
  std::vector<double> labels;   ///< higher is better
};

/// The paper's Oracle-svm: a linear SVM-rank (dlib's svm_rank_trainer) trained once on
/// labelled candidate sets; it scores by w . phi and never learns from feedback. Multi-level
/// labels become one ranking pair per query and level L > min: candidates labelled >= L
/// should rank above those labelled < L.
class OracleSvm : public Learner {
 public:
  /// @param c the SVM's regularisation constant (dlib's C)
  OracleSvm(const std::vector<LabelledSet>& training, double c = 1.0);
  std::string name() const override { return "oracle-svm"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<OracleSvm>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override { return candidates.phi * w_; }
  void update(const FeedbackEvent&) override {}
  nlohmann::json parameters() const override;
  Eigen::VectorXd linear_weights() const override { return w_; }
  const Eigen::VectorXd& weights() const { return w_; }

 private:
  Eigen::VectorXd w_;
  double c_;
};

}  // namespace coactive
