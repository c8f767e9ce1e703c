// The rule users: a second family of simulated users, not linear in phi (docs/protocol.md,
// *Rule users*).
#include "coactive/eval/rule_user.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/eval/linear_user.h"
#include "coactive/features/features.h"

namespace coactive {

namespace {

/// The q-quantile (linear interpolation) of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto low = static_cast<std::size_t>(std::floor(at));
  const std::size_t high = std::min(low + 1, sorted.size() - 1);
  return sorted[low] + (at - static_cast<double>(low)) * (sorted[high] - sorted[low]);
}

std::string short_number(double v) {
  std::ostringstream text;
  text << std::setprecision(3) << v;
  return text.str();
}

/// Whether dimension d varies among the scenario's candidates by more than rounding
/// (1e-9 relative to its largest magnitude, 1e-12 absolute).
bool varies(const Scenario& s, Eigen::Index d) {
  if (s.raw_features.rows() < 2 || d >= s.raw_features.cols()) return false;
  const auto column = s.raw_features.col(d);
  return column.maxCoeff() - column.minCoeff() > 1e-9 * column.cwiseAbs().maxCoeff() + 1e-12;
}

/// The dimensions that vary among the candidates of at least a quarter of `domain`'s
/// scenarios, each with its values over those scenarios' candidates (sorted).
std::map<Eigen::Index, std::vector<double>> varying_dimensions(const std::vector<const Scenario*>& domain) {
  Eigen::Index dimensions = 0;
  for (const Scenario* s : domain) dimensions = std::max(dimensions, s->raw_features.cols());
  std::map<Eigen::Index, std::vector<double>> out;
  for (Eigen::Index d = 0; d < dimensions; ++d) {
    std::size_t count = 0;
    for (const Scenario* s : domain) count += varies(*s, d) ? 1 : 0;
    if (count == 0 || 4 * count < domain.size()) continue;
    std::vector<double>& values = out[d];
    for (const Scenario* s : domain)
      if (varies(*s, d))
        for (Eigen::Index r = 0; r < s->raw_features.rows(); ++r) values.push_back(s->raw_features(r, d));
    std::sort(values.begin(), values.end());
  }
  return out;
}

}  // namespace

double RuleTerm::violation(double value) const {
  const double past = larger_is_worse ? value - threshold : threshold - value;
  return std::clamp(past / width, 0.0, 1.0);
}

double PreferenceRule::penalty(const Eigen::Ref<const Eigen::RowVectorXd>& phi, AttributeMask held) const {
  if (held_attribute && !(held & (AttributeMask{1} << *held_attribute))) return 0.0;
  double p = weight;
  for (const RuleTerm& term : terms) p *= term.violation(phi[term.dimension]);
  return p;
}

std::string PreferenceRule::describe() const {
  std::ostringstream text;
  text << short_number(weight) << " when ";
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const RuleTerm& t = terms[i];
    if (i) text << " and ";
    text << t.feature << (t.larger_is_worse ? " > " : " < ") << short_number(t.threshold) << " (full at "
         << short_number(t.larger_is_worse ? t.threshold + t.width : t.threshold - t.width) << ")";
  }
  if (held_attribute) text << ", only when holding " << held_attribute_name;
  return text.str();
}

RuleUser::RuleUser(const Dataset& dataset, std::uint64_t seed, RuleUserOptions options)
    : name_("rules-" + std::to_string(seed)) {
  const std::vector<FeatureInfo> table = feature_table(dataset.vocabulary);
  std::vector<const Scenario*> everything;
  AttributeMask held_any = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      everything.push_back(&s);
      held_any |= s.scene.manipulated.attributes;
    }
  // The rules' domains: every scenario, or those whose held object carries one attribute.
  struct Domain {
    std::optional<std::size_t> attribute;
    std::map<Eigen::Index, std::vector<double>> values;
    std::vector<Eigen::Index> dimensions;
  };
  auto domain_of = [&](std::optional<std::size_t> attribute) {
    Domain domain{attribute, {}, {}};
    std::vector<const Scenario*> members;
    for (const Scenario* s : everything)
      if (!attribute || (s->scene.manipulated.attributes & (AttributeMask{1} << *attribute))) members.push_back(s);
    domain.values = varying_dimensions(members);
    for (const auto& [d, values] : domain.values) domain.dimensions.push_back(d);
    return domain;
  };
  const Domain all = domain_of(std::nullopt);
  if (all.dimensions.size() < 2)
    throw InputError("", "--user", "fewer than two features vary among the dataset's candidates: no rule user can be drawn");
  std::vector<Domain> held;
  for (std::size_t a = 0; a < dataset.vocabulary.size(); ++a)
    if (held_any & (AttributeMask{1} << a))
      if (Domain d = domain_of(a); d.dimensions.size() >= 2) held.push_back(std::move(d));

  Rng rng(derive_seed(seed, 0x7275ULL));
  // A term that at least 5% of the domain's candidates violate (a rule nothing breaks is no
  // preference: clearances capped at 1 m, say, above a threshold of 1 m); redrawn otherwise,
  // at most 50 times.
  auto draw_term = [&](const Domain& domain, Eigen::Index avoid) {
    RuleTerm term;
    for (int attempt = 0; attempt < 50; ++attempt) {
      Eigen::Index d = avoid;
      while (d == avoid) d = domain.dimensions[static_cast<std::size_t>(rng() % domain.dimensions.size())];
      const std::vector<double>& values = domain.values.at(d);
      term.dimension = d;
      term.feature = table[static_cast<std::size_t>(d)].name;
      term.larger_is_worse = (rng() & 1ULL) != 0;
      const double q = uniform(rng, 0.25, 0.75);
      term.threshold = quantile(values, term.larger_is_worse ? q : 1.0 - q);
      const double spread = quantile(values, 0.95) - quantile(values, 0.05);
      term.width = 0.25 * (spread > 0.0 ? spread : values.back() - values.front());
      const auto violated = std::count_if(values.begin(), values.end(), [&](double v) { return term.violation(v) > 0.0; });
      if (20 * static_cast<std::size_t>(violated) >= values.size()) break;
    }
    return term;
  };
  const std::size_t total = options.thresholds + options.interactions;
  for (std::size_t k = 0; k < total; ++k) {
    PreferenceRule rule;
    const bool conditioned = uniform(rng, 0.0, 1.0) < options.conditioned_share && !held.empty();
    const Domain& domain = conditioned ? held[static_cast<std::size_t>(rng() % held.size())] : all;
    if (domain.attribute) {
      rule.held_attribute = domain.attribute;
      rule.held_attribute_name = dataset.vocabulary.names()[*domain.attribute];
    }
    rule.terms.push_back(draw_term(domain, -1));
    if (k >= options.thresholds) rule.terms.push_back(draw_term(domain, rule.terms.front().dimension));
    rule.weight = uniform(rng, 0.4, 1.0);
    rules_.push_back(std::move(rule));
  }
}

double RuleUser::utility(const Eigen::Ref<const Eigen::RowVectorXd>& phi, AttributeMask held) const {
  double worst = 0.0, sum = 0.0;
  for (const PreferenceRule& rule : rules_) {
    const double p = rule.penalty(phi, held);
    worst = std::max(worst, p);
    sum += p;
  }
  const double mean = rules_.empty() ? 0.0 : sum / static_cast<double>(rules_.size());
  return 5.0 - 3.0 * worst - mean;
}

std::vector<double> RuleUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  std::map<std::string, Eigen::Index> rows;
  if (scenario.raw_features.rows() == static_cast<Eigen::Index>(scenario.trajectories.size()))
    for (std::size_t i = 0; i < scenario.trajectories.size(); ++i) rows[scenario.trajectories[i].id] = static_cast<Eigen::Index>(i);
  const AttributeMask held = scenario.scene.manipulated.attributes;
  std::optional<CollisionWorkspace> workspace;
  std::vector<double> out;
  for (const Trajectory& t : trajectories) {
    if (const auto row = rows.find(t.id); row != rows.end()) {
      out.push_back(utility(scenario.raw_features.row(row->second), held));
      continue;
    }
    if (!scenario.world) throw InputError("", "user", "scenario '" + scenario.id + "' has no collision world to featurise a new trajectory");
    if (!workspace) workspace.emplace(scenario.world->make_workspace());
    const Eigen::VectorXd phi = trajectory_features(*scenario.world, t, FeatureOptions{}, *workspace);
    out.push_back(utility(phi.transpose(), held));
  }
  return out;
}

std::optional<std::uint64_t> rule_user_seed(const std::string& name, const std::string& field) {
  const std::string prefix = "rules-";
  if (name.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string digits = name.substr(prefix.size());
  std::uint64_t seed = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), seed);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size())
    throw InputError("", field, "'" + name + "': a rule user is rules-N, N a whole number (its seed)");
  return seed;
}

double linear_fit_r2(const Dataset& dataset, const std::vector<std::vector<double>>& scores) {
  const FeatureScaling scaling = training_candidates_scaling(dataset);
  std::vector<Eigen::MatrixXd> scaled;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) scaled.push_back(scaling.apply_rows(s.raw_features));
  std::vector<std::pair<const Eigen::MatrixXd*, const std::vector<double>*>> contexts;
  for (std::size_t k = 0; k < scaled.size() && k < scores.size(); ++k) contexts.emplace_back(&scaled[k], &scores[k]);
  return fit_centred(contexts, static_cast<Eigen::Index>(scaling.names.size())).r2;
}

}  // namespace coactive
