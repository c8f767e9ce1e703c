#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/svm_rank.h"

namespace coactive {

/// The settings of OracleForest, fixed before any experiment (docs/learning.md).
struct ForestOptions {
  std::size_t trees = 200;               ///< dlib's default is 1000; 200 for the sweeps' time
  std::size_t min_samples_per_leaf = 5;  ///< dlib's default
  double feature_fraction = 1.0 / 3.0;   ///< features tried at each split (dlib's default)
  std::string seed = "coactive-forest";  ///< dlib's seed string; tree i draws from seed + i
};

/// A score not linear in phi, trained on labels like Oracle-svm: a random forest regression
/// (Breiman 2001; dlib's random_forest_regression_trainer) of each candidate's label minus
/// the mean label of its set, so that it learns what ranks a candidate within its context,
/// not how good a context is. Scores are the forest's prediction; it never learns from
/// feedback. Named `oracle-forest`: the reference of what every label carries through phi to
/// unseen scenes when the score may be any function of phi, beside Oracle-svm's linear one.
/// The same forest for the same training sets and options, whatever the thread count.
class OracleForest : public Learner {
 public:
  OracleForest(const std::vector<LabelledSet>& training, ForestOptions options = {});
  ~OracleForest() override;
  OracleForest(const OracleForest& other);
  OracleForest& operator=(const OracleForest&) = delete;
  std::string name() const override { return "oracle-forest"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<OracleForest>(*this); }
  Eigen::VectorXd score(const CandidateSet& candidates) const override;
  void update(const FeedbackEvent&) override {}
  /// {"trees", "min_samples_per_leaf", "feature_fraction", "seed", "features", "forest": the
  /// trained forest in dlib's serialisation, base64}.
  nlohmann::json parameters() const override;
  /// Restores parameters() (the model file's "parameters").
  /// @throws InputError naming the field for a forest that is not one or has another width
  static std::unique_ptr<OracleForest> from_parameters(const JsonField& parameters, std::size_t dimensions);
  const ForestOptions& options() const { return options_; }

 private:
  OracleForest() = default;
  struct Forest;
  std::unique_ptr<Forest> forest_;
  ForestOptions options_;
  std::size_t dimensions_ = 0;
};

}  // namespace coactive
