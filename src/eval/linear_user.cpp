// The linear user of Theorem 1, fitted to a dataset's labels.
#include "coactive/eval/linear_user.h"

#include <algorithm>
#include <limits>

#include <Eigen/Cholesky>

#include "coactive/core/error.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"

namespace coactive {

CentredFit fit_centred(const std::vector<std::pair<const Eigen::MatrixXd*, const std::vector<double>*>>& contexts,
                       Eigen::Index dimensions) {
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(dimensions, dimensions);
  Eigen::VectorXd moment = Eigen::VectorXd::Zero(dimensions);
  double total = 0.0;
  std::vector<std::pair<Eigen::MatrixXd, Eigen::VectorXd>> centred;
  for (const auto& [phi, scores] : contexts) {
    Eigen::MatrixXd x = phi->rowwise() - phi->colwise().mean();
    Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(scores->data(), static_cast<Eigen::Index>(scores->size()));
    y.array() -= y.mean();
    gram += x.transpose() * x;
    moment += x.transpose() * y;
    total += y.squaredNorm();
    centred.emplace_back(std::move(x), std::move(y));
  }
  const double ridge = 1e-6 * (gram.trace() / static_cast<double>(dimensions) + 1e-12);
  CentredFit fit;
  fit.w = (gram + ridge * Eigen::MatrixXd::Identity(dimensions, dimensions)).ldlt().solve(moment);
  double residual = 0.0;
  for (const auto& [x, y] : centred) residual += (y - x * fit.w).squaredNorm();
  fit.r2 = total > 0.0 ? 1.0 - residual / total : 0.0;
  return fit;
}

FeatureScaling training_candidates_scaling(const Dataset& dataset) {
  const std::vector<std::string> names = feature_names(dataset.vocabulary);
  const auto d = static_cast<Eigen::Index>(names.size());
  Eigen::Index rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios)
      if (s.role == "train") rows += s.raw_features.rows();
  Eigen::MatrixXd fitting(rows, d);
  rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios)
      if (s.role == "train") {
        fitting.middleRows(rows, s.raw_features.rows()) = s.raw_features;
        rows += s.raw_features.rows();
      }
  return FeatureScaling::fit(fitting, names);
}

LinearUser::LinearUser(const Dataset& dataset) {
  scaling_ = training_candidates_scaling(dataset);
  const auto d = static_cast<Eigen::Index>(scaling_.names.size());
  std::vector<Eigen::MatrixXd> scaled;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) scaled.push_back(scaling_.apply_rows(s.raw_features));
  std::vector<std::pair<const Eigen::MatrixXd*, const std::vector<double>*>> contexts;
  std::size_t k = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) contexts.emplace_back(&scaled[k++], &s.labels);
  const CentredFit fit = fit_centred(contexts, d);
  w_ = fit.w;
  r2_ = fit.r2;
  double widest = 0.0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      const Eigen::VectorXd values = scaling_.apply_rows(s.raw_features) * w_;
      Known known;
      known.lowest = values.size() ? values.minCoeff() : 0.0;
      for (std::size_t i = 0; i < s.trajectories.size(); ++i) known.by_id[s.trajectories[i].id] = values[static_cast<Eigen::Index>(i)];
      if (values.size()) widest = std::max(widest, values.maxCoeff() - values.minCoeff());
      known_[&s] = std::move(known);
    }
  scale_ = widest > 0.0 ? 4.0 / widest : 1.0;
}

std::vector<double> LinearUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  const auto found = known_.find(&scenario);
  // A scenario of its own (a fresh-pool pool) has the same scene: its offset is that of the
  // dataset's scenario with the same scene name, else its own candidates'.
  const Known* known = found != known_.end() ? &found->second : nullptr;
  if (!known)
    for (const auto& [other, k] : known_)
      if (other->scene.name == scenario.scene.name && other->id == scenario.id.substr(0, scenario.id.find('#'))) known = &k;
  if (!known) throw InputError("", "user", "the linear user was fitted to another dataset (scenario '" + scenario.id + "')");
  std::vector<double> out;
  CollisionWorkspace workspace = scenario.world->make_workspace();
  for (const Trajectory& t : trajectories) {
    double value = 0.0;
    if (const auto id = known->by_id.find(t.id); id != known->by_id.end()) {
      value = id->second;
    } else {
      value = scaling_.apply(trajectory_features(*scenario.world, t, FeatureOptions{}, workspace)).dot(w_);
    }
    out.push_back(1.0 + scale_ * (value - known->lowest));
  }
  return out;
}

}  // namespace coactive
