#include "coactive/suites/expert_user.h"

#include <algorithm>

namespace coactive {

std::vector<double> ExpertUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  const Scene& scene = scenario.scene;
  const CollisionWorld& world = *scenario.world;
  // The scenario's own candidate set is scored as a set.
  const bool own_set = trajectories.size() == scenario.trajectories.size() &&
                       std::equal(trajectories.begin(), trajectories.end(), scenario.trajectories.begin(),
                                  [](const Trajectory& a, const Trajectory& b) { return a.id == b.id; });
  if (own_set || scenario.trajectories.empty()) return expert_.scores(scene, world, trajectories);
  const auto shortest = std::min_element(
      scenario.trajectories.begin(), scenario.trajectories.end(),
      [](const Trajectory& a, const Trajectory& b) { return a.object_length < b.object_length; });
  std::vector<double> out;
  for (const Trajectory& t : trajectories) {
    const auto assessments = expert_.assess_candidates(scene, world, {*shortest, t});
    out.push_back(expert_.utility(assessments[1]));
  }
  return out;
}

}  // namespace coactive
