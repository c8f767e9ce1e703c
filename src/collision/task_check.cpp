#include "coactive/collision/task_check.h"

#include <iomanip>
#include <sstream>

#include "coactive/core/error.h"

namespace coactive {
namespace {
std::string describe(const std::vector<Contact>& contacts) {
  std::ostringstream text;
  text << std::setprecision(3);
  for (std::size_t i = 0; i < contacts.size() && i < 4; ++i)
    text << (i ? ", " : "") << contacts[i].first << " with " << contacts[i].second << " (" << contacts[i].depth * 1000
         << " mm deep)";
  if (contacts.size() > 4) text << " and " << contacts.size() - 4 << " more";
  return text.str();
}
}  // namespace

Eigen::VectorXd start_configuration(const Scene& scene, const RobotModel& robot) {
  if (scene.robot.start) return robot.checked_configuration(*scene.robot.start, scene.source, "robot.start");
  if (!scene.robot.start_state.empty()) {
    if (const auto q = robot.named_state(scene.robot.start_state)) return *q;
    std::string names;
    for (const auto& [name, unused] : robot.named_states()) names += (names.empty() ? "" : ", ") + name;
    throw InputError(scene.source, "robot.start",
                     robot.srdf_source().empty()
                         ? "'" + scene.robot.start_state + "' names an SRDF group state, but the robot has no SRDF"
                         : "no group state '" + scene.robot.start_state + "' of " + robot.srdf_source() +
                               " covers the chain's joints (states that do: " + (names.empty() ? "none" : names) + ")");
  }
  return robot.default_start();
}

Eigen::VectorXd validate_task(const CollisionWorld& world) {
  const Scene& scene = world.scene();
  if (const auto contacts = world.body_contacts(); !contacts.empty())
    throw InputError(scene.source, "robot.base_pose", "the robot's body intersects the scene: " + describe(contacts));
  const Eigen::VectorXd start = start_configuration(scene, world.robot());
  CollisionWorkspace workspace = world.make_workspace();
  if (const auto contacts = world.contacts(start, workspace); !contacts.empty())
    throw InputError(scene.source, scene.robot.start || !scene.robot.start_state.empty() ? "robot.start" : "robot.start (default)",
                     "the start configuration is in collision: " + describe(contacts));
  if (const auto contacts = world.held_object_contacts(scene.manipulated.goal, workspace); !contacts.empty())
    throw InputError(scene.source, "manipulated.goal",
                     "the object at its goal pose intersects the scene: " + describe(contacts));
  return start;
}

TaskCheck check_task(const CollisionWorld& world, const IkOptions& ik_options) {
  const Scene& scene = world.scene();
  const RobotModel& robot = world.robot();
  TaskCheck check;
  check.start = validate_task(world);
  CollisionWorkspace workspace = world.make_workspace();
  std::tie(check.start_clearance, check.start_closest) = world.arm_clearance(check.start, workspace);
  const Pose goal = scene.manipulated.goal;

  IkSolver solver(robot);
  IkOptions options = ik_options;
  if (!options.initial_guess) options.initial_guess = check.start;
  CollisionWorkspace ik_workspace = world.make_workspace();
  check.goal = solver.solve(world.goal_tool_pose(), options,
                            [&](const Eigen::VectorXd& q) { return world.is_valid(q, ik_workspace); });
  check.goal_distances = world.object_distances(goal, workspace);
  check.goal_clearance = world.clearance(goal, workspace);
  if (check.goal.success) std::tie(check.goal_arm_clearance, check.goal_closest) = world.arm_clearance(check.goal.q, workspace);
  return check;
}

}  // namespace coactive
