#pragma once
// ROS 2 message formats written without a ROS installation (docs/planning.md, *Executable
// trajectories*).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/planning/time_parameterization.h"

namespace coactive {

/// A timed trajectory as a ROS 2 trajectory_msgs/msg/JointTrajectory in JSON: {"header":
/// {"stamp": {"sec", "nanosec"}, "frame_id"}, "joint_names", "points": [{"positions",
/// "velocities", "accelerations", "effort": [], "time_from_start": {"sec", "nanosec"}}]}.
nlohmann::json joint_trajectory_to_json(const std::vector<std::string>& joint_names, const TimedTrajectory& timed,
                                        const std::string& frame_id = "");

/// The same message as YAML, the text `ros2 topic pub <topic> trajectory_msgs/msg/JointTrajectory`
/// and the rosbag tools take (numbers with 17 significant digits).
std::string joint_trajectory_to_yaml(const std::vector<std::string>& joint_names, const TimedTrajectory& timed,
                                     const std::string& frame_id = "");

}  // namespace coactive
