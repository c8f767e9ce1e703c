// Explanations of a linear model's preference between two candidates, by feature group.
// Touches only feature vectors and the dimension table.
#include "coactive/learning/explain.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "coactive/learning/kernel_learner.h"

namespace coactive {

namespace {

/// The reader's group of a feature, and its description.
std::pair<std::string, std::string> group_of(const FeatureInfo& f) {
  std::string name = f.name, prefix, condition;
  if (name.rfind("held-", 0) == 0) {  // a copy conditioned on a held attribute
    const std::size_t dot = name.find('.');
    prefix = name.substr(0, dot) + ".";
    condition = ", when holding a '" + name.substr(5, dot - 5) + "' object";
    name = name.substr(dot + 1);
  }
  auto in = [&](const char* part) { return name.find(part) != std::string::npos; };
  std::string key, words;
  if (name.rfind("oo.", 0) == 0) {
    const std::string pair = name.substr(3, name.rfind('.') - 3);  // "<p>-<q>"
    const std::size_t dash = pair.find('-');
    key = "oo." + pair;
    words = "how the held '" + pair.substr(dash + 1) + "' object passes near and above '" + pair.substr(0, dash) + "' objects";
  } else if (name.rfind("arm.", 0) == 0) {
    key = "arm", words = "the arm's posture (wrist and elbow positions about the shoulder)";
  } else if (name.rfind("object.", 0) == 0 && (in("tilt") || in("cos_max_tilt"))) {
    key = "object-orientation", words = "how far the held object tilts, and how its tilt oscillates";
  } else if (name.rfind("object.", 0) == 0) {
    key = "object-oscillation", words = "how the held object's position oscillates (low and high frequencies)";
  } else if (name.rfind("env.", 0) == 0) {
    key = "object-environment", words = "the held object's clearance from surfaces and the goal, and its height's oscillation";
  } else if (name.rfind("motion.", 0) == 0) {
    key = "motion", words = "the path's length and duration";
  } else {
    key = f.group, words = f.group;
  }
  return {prefix + key, words + condition};
}

std::string signed_number(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << v;
  return s.str();
}

std::string significant(double v) {
  std::ostringstream s;
  s << std::setprecision(3) << v;
  return s.str();
}

}  // namespace

PreferenceExplanation explain_preference(const Eigen::VectorXd& w, const Eigen::VectorXd& scaled_a,
                                         const Eigen::VectorXd& scaled_b, const Eigen::VectorXd& raw_a,
                                         const Eigen::VectorXd& raw_b, const std::vector<FeatureInfo>& table,
                                         const Eigen::MatrixXd* covariance) {
  PreferenceExplanation out;
  out.score_a = w.dot(scaled_a);
  out.score_b = w.dot(scaled_b);
  const Eigen::VectorXd difference = scaled_a - scaled_b;
  if (covariance) out.difference_deviation = std::sqrt(std::max(0.0, difference.dot(*covariance * difference)));
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double c = w[k] * difference[k];
    if (c == 0.0) continue;
    const auto [key, words] = group_of(table[i]);
    auto [at, inserted] = index.emplace(key, out.groups.size());
    if (inserted) out.groups.push_back({key, words, 0.0, {}});
    GroupContribution& g = out.groups[at->second];
    g.contribution += c;
    g.features.push_back({i, table[i].name, table[i].meaning, table[i].unit, raw_a[k], raw_b[k], c});
  }
  for (GroupContribution& g : out.groups)
    std::stable_sort(g.features.begin(), g.features.end(),
                     [](const auto& x, const auto& y) { return std::abs(x.contribution) > std::abs(y.contribution); });
  std::stable_sort(out.groups.begin(), out.groups.end(),
                   [](const auto& x, const auto& y) { return std::abs(x.contribution) > std::abs(y.contribution); });
  return out;
}

PreferenceExplanation explain_kernel_preference(const KernelPreferenceLearner& learner, const Eigen::VectorXd& scaled_a,
                                                const Eigen::VectorXd& scaled_b, const Eigen::VectorXd& raw_a,
                                                const Eigen::VectorXd& raw_b, const std::vector<FeatureInfo>& table) {
  const Eigen::VectorXd& mean = learner.belief().mean();
  const Eigen::Index d = scaled_a.size();
  PreferenceExplanation out = explain_preference(mean.head(d), scaled_a, scaled_b, raw_a, raw_b, table);
  Eigen::MatrixXd pair(2, d);
  pair.row(0) = scaled_a.transpose();
  pair.row(1) = scaled_b.transpose();
  const Eigen::MatrixXd expanded = learner.expand(pair);
  const Eigen::VectorXd difference = (expanded.row(0) - expanded.row(1)).transpose();
  const double kernel = difference.tail(mean.size() - d).dot(mean.tail(mean.size() - d));
  out.score_a = expanded.row(0).dot(mean);
  out.score_b = expanded.row(1).dot(mean);
  out.difference_deviation =
      std::sqrt(std::max(0.0, difference.dot(learner.belief().covariance() * difference)));
  if (kernel != 0.0) {
    out.groups.push_back({"kernel", "how the features act together (the kernel part of the score)", kernel, {}});
    std::stable_sort(out.groups.begin(), out.groups.end(),
                     [](const auto& x, const auto& y) { return std::abs(x.contribution) > std::abs(y.contribution); });
  }
  return out;
}

std::vector<std::string> explanation_sentences(const PreferenceExplanation& explanation, const std::string& a,
                                               const std::string& b, std::size_t groups) {
  std::vector<std::string> out;
  for (std::size_t g = 0; g < explanation.groups.size() && g < groups; ++g) {
    const GroupContribution& group = explanation.groups[g];
    std::ostringstream s;
    s << group.description << ": favours " << (group.contribution > 0 ? a : b) << " by "
      << signed_number(std::abs(group.contribution));
    if (!group.features.empty()) {
      const FeatureContribution& f = group.features.front();
      const std::string unit = f.unit.empty() || f.unit == "1" ? std::string() : " " + f.unit;
      s << " (mostly " << f.name << ", " << f.meaning << ": " << a << " " << significant(f.raw_a) << unit << ", " << b << " "
        << significant(f.raw_b) << unit << ")";
    }
    out.push_back(s.str());
  }
  return out;
}

nlohmann::json explanation_to_json(const PreferenceExplanation& explanation, const std::string& a, const std::string& b,
                                   std::size_t groups) {
  nlohmann::json list = nlohmann::json::array();
  for (const GroupContribution& g : explanation.groups) {
    nlohmann::json features = nlohmann::json::array();
    for (const FeatureContribution& f : g.features)
      features.push_back({{"name", f.name}, {"meaning", f.meaning}, {"unit", f.unit}, {"a", f.raw_a}, {"b", f.raw_b},
                          {"contribution", f.contribution}});
    list.push_back({{"group", g.group}, {"description", g.description}, {"contribution", g.contribution}, {"features", features}});
  }
  nlohmann::json out = {{"a", a},
                        {"b", b},
                        {"score_a", explanation.score_a},
                        {"score_b", explanation.score_b},
                        {"difference", explanation.score_a - explanation.score_b},
                        {"sentences", explanation_sentences(explanation, a, b, groups)},
                        {"groups", list}};
  out["difference_deviation"] =
      explanation.difference_deviation ? nlohmann::json(*explanation.difference_deviation) : nlohmann::json(nullptr);
  return out;
}

}  // namespace coactive
