// `coactive sample|rank --format joint-trajectory|joint-trajectory-yaml`: the candidates timed
// within the joint limits and written as ROS 2 JointTrajectory messages.
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/planning/ros_formats.h"
#include "coactive/planning/time_parameterization.h"
#include "commands.h"

namespace coactive::cli {

/// The candidates timed within the joint limits as ROS 2 JointTrajectory messages
/// (docs/planning.md, *Executable trajectories*): one JSON document, or YAML documents.
void write_joint_trajectories(const TimedOutputOptions& options, const CollisionWorld& world,
                              const std::vector<Trajectory>& trajectories, const nlohmann::json& extra) {
  const RobotModel& robot = world.robot();
  const JointLimits limits = joint_limits(robot, options.timing);
  const std::vector<std::string> names = robot.joint_names();
  nlohmann::json entries = nlohmann::json::array();
  std::ostringstream yaml;
  CollisionWorkspace workspace = world.make_workspace();
  for (const Trajectory& t : trajectories) {
    const TimedTrajectory timed = time_parameterize(t, robot, options.timing);
    std::size_t invalid = 0;
    for (const TimedSample& s : timed.samples) invalid += world.is_valid(robot.wrap(s.position), workspace) ? 0 : 1;
    const LimitCheck check = check_limits(timed, limits);
    entries.push_back({{"id", t.id},
                       {"duration", timed.duration},
                       {"time_scale", timed.time_scale},
                       {"max_tool_deviation", timed.max_tool_deviation},
                       {"samples_in_collision", invalid},
                       {"largest_velocity_ratio", std::max(check.velocity_ratio, check.reported_velocity_ratio)},
                       {"largest_acceleration_ratio", std::max(check.acceleration_ratio, check.reported_acceleration_ratio)},
                       {"joint_trajectory", joint_trajectory_to_json(names, timed, robot.frames().front().link)}});
    yaml << "# coactive trajectory " << t.id << ": " << timed.duration << " s, tool within " << timed.max_tool_deviation * 1000.0
         << " mm of the planned path, " << invalid << " samples in collision\n"
         << joint_trajectory_to_yaml(names, timed, robot.frames().front().link) << "---\n";
  }
  std::string text;
  if (options.format == "joint-trajectory") {
    nlohmann::json document = {{"format", "coactive-joint-trajectories"},
                               {"version", 1},
                               {"scene", world.scene().name},
                               {"robot", robot.name()},
                               {"limits", {{"velocity", std::vector<double>(limits.velocity.data(), limits.velocity.data() + limits.velocity.size())},
                                           {"acceleration", std::vector<double>(limits.acceleration.data(), limits.acceleration.data() + limits.acceleration.size())}}},
                               {"sample_period", options.timing.sample_period}};
    document.update(extra);
    document["trajectories"] = entries;
    text = document.dump() + "\n";
  } else {
    text = yaml.str();
  }
  if (options.out.empty()) {
    std::cout << text << std::flush;
    if (!std::cout) throw std::runtime_error("writing the trajectories to stdout failed");
  } else {
    write_file_atomically(options.out, text, "--out");
  }
}

}  // namespace coactive::cli
