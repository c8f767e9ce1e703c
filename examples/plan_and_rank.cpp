// The whole pipeline against an installed coactive (coactive::coactive): the built-in default
// scene, its robot, a checked task, diverse candidate trajectories, their features, and the
// Manual ranking next to an untrained TPP taught by one piece of coactive feedback.
#include <iostream>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/scene.h"
#include "coactive/features/features.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/scaling.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/robot_model.h"

int main() {
  const coactive::Scene scene = coactive::default_scene();
  const coactive::RobotModel robot = coactive::RobotModel::load(scene.robot, scene.source);
  const coactive::CollisionWorld world(scene, robot);
  coactive::SamplerOptions options;
  options.count = 8;
  options.seed = 3;
  const coactive::SampleReport report =
      coactive::sample_trajectories(world, coactive::start_configuration(scene, robot), options);
  std::cout << scene.name << ": " << report.trajectories.size() << " candidates (" << coactive::sample_status_name(report.status)
            << ")\n";
  if (report.trajectories.size() < 2) return 1;
  const Eigen::MatrixXd raw = coactive::candidate_features(world, report.trajectories, coactive::FeatureOptions{}, 0);
  std::vector<std::string> names, groups;
  for (const coactive::FeatureInfo& f : coactive::feature_table(scene.vocabulary)) names.push_back(f.name), groups.push_back(f.group);
  const coactive::FeatureScaling scaling = coactive::FeatureScaling::fit(raw, names);
  const coactive::CandidateSet set{"default", scaling.apply_rows(raw), &report.trajectories, &scene, &world};
  const auto manual = coactive::rank_by_score(coactive::ManualRanker().score(set), 0);
  std::cout << "Manual ranks first " << report.trajectories[manual.front()].id << "\n";
  // One piece of feedback: the user prefers Manual's choice to TPP's untrained top.
  auto tpp = coactive::make_learner("tpp", coactive::LearnerSettings{1.0, groups});
  const auto before = tpp->presentation(set, 0);
  if (before.front() != manual.front())
    tpp->update({"default", set.phi.row(static_cast<Eigen::Index>(before.front())).transpose(),
                 set.phi.row(static_cast<Eigen::Index>(manual.front())).transpose(), "click-one-to-replace-top", nullptr});
  std::cout << "TPP ranks first " << report.trajectories[tpp->presentation(set, 0).front()].id << " after the feedback\n";
  return 0;
}
