// The Geometric and Manual baselines (docs/learning.md): fixed rankings from geometry.
#include "coactive/learning/baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/geometry.h"
#include "coactive/core/scene.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

Eigen::VectorXd GeometricRanker::score(const CandidateSet& candidates) const {
  const auto& trajectories = *candidates.trajectories;
  Eigen::VectorXd s(static_cast<Eigen::Index>(trajectories.size()));
  for (std::size_t i = 0; i < trajectories.size(); ++i) s[static_cast<Eigen::Index>(i)] = -trajectories[i].joint_length;
  return s;
}

namespace {
bool has(const Scene& scene, AttributeMask mask, const char* attribute) {
  const auto index = scene.vocabulary.index_of(attribute);
  return index && (mask & (AttributeMask{1} << *index));
}
}  // namespace

Eigen::VectorXd ManualRanker::score(const CandidateSet& candidates) const {
  const Scene& scene = *candidates.scene;
  const auto& trajectories = *candidates.trajectories;
  const AttributeMask held = scene.manipulated.attributes;
  const bool liquid = has(scene, held, "liquid"), fragile = has(scene, held, "fragile"),
             sharp = has(scene, held, "sharp") || has(scene, held, "hot"), heavy = has(scene, held, "heavy");
  // Where the objects that matter are: their bounds, and the table's top.
  std::vector<Eigen::AlignedBox3d> humans, fragile_objects, electronics;
  double table_top = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& object = scene.objects[k];
    // Mesh bounds need the mesh: from the collision world when given, else meshes are skipped.
    const Eigen::AlignedBox3d bounds =
        candidates.world ? candidates.world->object_bounds(k) : world_bounds(object.shape, object.pose);
    if (bounds.isEmpty()) continue;
    if (has(scene, object.attributes, "human")) humans.push_back(bounds);
    if (has(scene, object.attributes, "fragile")) fragile_objects.push_back(bounds);
    if (has(scene, object.attributes, "electronic")) electronics.push_back(bounds);
    if (scene.table && object.name == *scene.table) table_top = bounds.max().z();
  }
  auto above = [](const Eigen::Vector3d& p, const Eigen::AlignedBox3d& b) {
    return p.x() >= b.min().x() && p.x() <= b.max().x() && p.y() >= b.min().y() && p.y() <= b.max().y() && p.z() > b.max().z();
  };
  Eigen::VectorXd s(static_cast<Eigen::Index>(trajectories.size()));
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Trajectory& t = trajectories[i];
    const Eigen::Vector3d goal_up = t.waypoints.back().object.linear().col(2);
    const double n = static_cast<double>(t.waypoints.size());
    double tilt = 0.0, height = 0.0, near_human = 0.0, over_fragile = 0.0, over_electronics = 0.0;
    for (const Waypoint& w : t.waypoints) {
      const Eigen::Vector3d p = w.object.translation();
      tilt = std::max(tilt, std::acos(std::clamp(w.object.linear().col(2).dot(goal_up), -1.0, 1.0)));
      if (std::isfinite(table_top)) height += std::max(0.0, p.z() - table_top) / n;
      for (const auto& h : humans) near_human += std::max(0.0, 0.6 - h.exteriorDistance(p)) / n;
      bool over_any_fragile = false;
      for (const auto& f : fragile_objects) over_any_fragile = over_any_fragile || above(p, f);
      over_fragile += over_any_fragile ? 1.0 / n : 0.0;
      bool over_any_electronics = false;
      for (const auto& e : electronics) over_any_electronics = over_any_electronics || above(p, e);
      over_electronics += over_any_electronics ? 1.0 / n : 0.0;
    }
    // Penalties in rough units of "badness", one per preference of the paper (section 6.1).
    double penalty = 0.1 * t.joint_length;       // a natural, short motion
    if (liquid) penalty += 3.0 * tilt + 2.0 * over_electronics;  // upright, never over electronics
    if (fragile) penalty += 2.0 * height + 1.0 * tilt;           // low and gentle
    if (sharp) penalty += 4.0 * near_human;                      // far from people
    if (heavy) penalty += 2.0 * over_fragile;                    // not over fragile things
    s[static_cast<Eigen::Index>(i)] = -penalty;
  }
  return s;
}

}  // namespace coactive
