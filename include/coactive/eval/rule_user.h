#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/core/attributes.h"
#include "coactive/eval/dataset.h"
#include "coactive/eval/user_model.h"

namespace coactive {

/// One condition of a rule: a feature of phi (the paper's, unscaled) past its threshold.
struct RuleTerm {
  Eigen::Index dimension = 0;
  std::string feature;           ///< the dimension's name (docs/features.md)
  bool larger_is_worse = true;   ///< false: values below the threshold offend
  double threshold = 0.0;
  double width = 1.0;            ///< > 0: how far past the threshold the violation reaches 1
  /// 0 up to the threshold, rising linearly to 1 at `width` past it in the bad direction.
  double violation(double value) const;
};

/// A rule of a rule user: a penalty of `weight` times the product of its terms' violations
/// (one term: a threshold; two: an interaction, which offends only when both do), applied
/// only when the held object carries `held_attribute` (when set).
struct PreferenceRule {
  std::vector<RuleTerm> terms;
  std::optional<std::size_t> held_attribute;  ///< index in the dataset's vocabulary
  std::string held_attribute_name;
  double weight = 1.0;  ///< in (0, 1]
  double penalty(const Eigen::Ref<const Eigen::RowVectorXd>& phi, AttributeMask held) const;
  /// In words, e.g. "0.62 when env.p1.table_dist < 0.031 (full at 0.012), only when holding liquid".
  std::string describe() const;
};

/// How many rules of each kind a rule user draws.
struct RuleUserOptions {
  std::size_t thresholds = 4;     ///< rules of one term
  std::size_t interactions = 3;   ///< rules of two terms
  double conditioned_share = 0.5; ///< chance that a rule applies only to one held attribute
};

/// The second family of simulated users (docs/protocol.md, *Rule users*): a person whose
/// judgement is a handful of rules drawn at random (seeded) over the paper's features, with
/// thresholds, interactions between two features, and conditions on the held object's
/// attributes, judging a trajectory mostly by its worst offence:
/// u = 5 - 3 max_k p_k - mean_k p_k, in [1, 5]. Not linear in phi by construction, and drawn
/// without looking at any learner or at the expert's formulas. A rule is first given its
/// domain: with probability `conditioned_share` the scenarios whose held object carries one
/// attribute (drawn among the held attributes whose scenarios have at least two such
/// features), else every scenario. Its features are drawn among the dimensions that vary (by
/// more than rounding) among the candidates of at least a quarter of the domain's scenarios;
/// a threshold at a quantile drawn in [0.25, 0.75] of the dimension's values there (the
/// upper quantile when larger is worse, a coin toss, else the lower), a width of a quarter of
/// the range between the 5% and 95% quantiles (of the whole range when those coincide), drawn
/// again (at most 50 times) when fewer than 5% of those values violate it; and a weight drawn
/// in [0.4, 1].
class RuleUser : public UserModel {
 public:
  /// @pre featurize_dataset(dataset) was called; the user scores any scenario of any dataset
  ///      with the same vocabulary (it keeps no reference to `dataset`)
  RuleUser(const Dataset& dataset, std::uint64_t seed, RuleUserOptions options = {});
  /// "rules-<seed>".
  std::string name() const override { return name_; }
  bool scores_new_trajectories() const override { return true; }
  /// Candidates of the scenario are scored from its raw features; other trajectories from
  /// their features computed in the scenario's world.
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;
  /// The utility of one feature vector for a held object with attributes `held`.
  double utility(const Eigen::Ref<const Eigen::RowVectorXd>& phi, AttributeMask held) const;
  const std::vector<PreferenceRule>& rules() const { return rules_; }

 private:
  std::string name_;
  std::vector<PreferenceRule> rules_;
};

/// The seed of a rule user's name ("rules-3": 3), nothing for other names.
/// @throws InputError naming `field` for "rules-" followed by anything but a whole number
std::optional<std::uint64_t> rule_user_seed(const std::string& name, const std::string& field = "--user");

/// R^2 of the least-squares fit, centred per scenario, of a user's scores of every scenario's
/// candidates on the paper's features scaled as eval scales them (fit_centred): 1 for a user
/// linear in phi. `scores` holds one vector per scenario, tasks and scenarios in dataset order.
/// @pre featurize_dataset(dataset) was called
double linear_fit_r2(const Dataset& dataset, const std::vector<std::vector<double>>& scores);

}  // namespace coactive
