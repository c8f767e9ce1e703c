#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/eval/dataset.h"
#include "coactive/eval/user_model.h"
#include "coactive/learning/scaling.h"

namespace coactive {

/// A least-squares fit of scores on features where only differences within a context count:
/// features and scores centred per context, w = (X'X + lambda I)^-1 X'y with the tiny ridge
/// lambda = 1e-6 (trace(X'X) / d + 1e-12), and R^2 = 1 - |y - X w|^2 / |y|^2 on the centred
/// scores (0 when no context's scores vary).
struct CentredFit {
  Eigen::VectorXd w;
  double r2 = 0.0;
};
/// @pre every matrix has `dimensions` columns and one row per score of its context
CentredFit fit_centred(const std::vector<std::pair<const Eigen::MatrixXd*, const std::vector<double>*>>& contexts,
                       Eigen::Index dimensions);

/// The scaling eval gives the paper's features: fitted on the candidates of every task's
/// training scenarios. @pre featurize_dataset(dataset) was called
FeatureScaling training_candidates_scaling(const Dataset& dataset);

/// The user for whom the paper's Theorem 1 holds: its judgement is linear in the paper's
/// features, s*(x, y) = w* . phi'(x, y) up to a constant per context (docs/protocol.md,
/// *A linear user*). w* is the least-squares fit of the dataset's labels on the features,
/// scaled with the suite's scaling (fitted on the training candidates, as eval does) and
/// centred per scenario, with the regret reference's tiny ridge. Scores are
/// 1 + k (w* . phi' - m_x): m_x the lowest w* . phi' among scenario x's candidates and k one
/// factor for the whole dataset that puts every scenario's candidates within [1, 5]; a
/// trajectory planned during the experiment is scored by the same formula (and may fall
/// outside [1, 5]: clamping would break the linearity).
class LinearUser : public UserModel {
 public:
  /// @pre featurize_dataset(dataset) was called; the dataset outlives the user
  explicit LinearUser(const Dataset& dataset);
  std::string name() const override { return "linear"; }
  bool scores_new_trajectories() const override { return true; }
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;
  const Eigen::VectorXd& weights() const { return w_; }
  /// R^2 of the fit of the labels (centred per scenario): how far the labels are from linear.
  double labels_r2() const { return r2_; }

 private:
  FeatureScaling scaling_;
  Eigen::VectorXd w_;
  double scale_ = 1.0, r2_ = 0.0;
  struct Known {
    double lowest = 0.0;
    std::map<std::string, double> by_id;  ///< w* . phi' of the scenario's candidates
  };
  std::map<const Scenario*, Known> known_;
};

}  // namespace coactive
