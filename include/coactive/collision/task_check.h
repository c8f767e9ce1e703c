#pragma once

#include <vector>

#include <Eigen/Core>

#include "coactive/collision/collision_world.h"
#include "coactive/robot/ik.h"

namespace coactive {

/// What a task's context says about feasibility: the start configuration, the goal
/// configuration found by IK, and the clearances of the held object at the goal.
struct TaskCheck {
  Eigen::VectorXd start;
  double start_clearance = 0.0;  ///< m, arm and held object to the scene at the start
  Contact start_closest;         ///< the pair at that distance (depth 0)
  IkResult goal;                 ///< goal.success tells whether the goal is reachable
  std::vector<ObjectDistance> goal_distances;  ///< held object at its goal to every object
  Clearance goal_clearance;
  double goal_arm_clearance = 0.0;  ///< m, arm and held object to the scene at the goal
  Contact goal_closest;
};

/// The start configuration of a scene: robot.start (validated against the chain), else the
/// robot's default start (docs/robots.md).
/// @throws InputError for a wrong joint count, NaN or values outside the limits
Eigen::VectorXd start_configuration(const Scene& scene, const RobotModel& robot);

/// Checks what makes a task's input inconsistent: the robot's body intersecting the scene
/// (field robot.base_pose), a start configuration in collision (robot.start) or the object
/// at its goal intersecting the scene (manipulated.goal). Returns the start configuration.
/// @throws InputError naming the scene file and the field
Eigen::VectorXd validate_task(const CollisionWorld& world);

/// Checks a task: the robot's body must not intersect the scene, the start must be
/// collision-free and the object at its goal must not intersect the scene (all bad input,
/// InputError naming the field); then solves IK for the
/// goal (collision-free, within limits, seeded restarts) and measures clearances.
TaskCheck check_task(const CollisionWorld& world, const IkOptions& ik_options = {});

}  // namespace coactive
