#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"
#include "coactive/core/pose.h"
#include "coactive/robot/robot_model.h"

namespace coactive {

class CollisionWorld;

/// The longest a candidate trajectory may last (s): an hour. Time stamps read from a file
/// beyond it (or below 0) are bad input, and a timing beyond it is refused.
inline constexpr double kMaxTrajectoryDuration = 3600.0;

/// One waypoint of a trajectory: the joint configuration and the frames the features need,
/// all in the world frame.
struct Waypoint {
  double t = 0.0;  ///< s from the start
  Eigen::VectorXd q;
  Pose object = Pose::Identity();  ///< held object
  Pose tool = Pose::Identity();
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
};

/// A candidate trajectory y: waypoints evenly spaced in joint-space arc length, time-stamped
/// at constant joint-space speed (docs/planning.md).
struct Trajectory {
  std::string id;
  double duration = 0.0;  ///< s
  std::vector<Waypoint> waypoints;
  std::string method;  ///< how it was sampled ("rrtconnect", "rrt", "geometric", ...)
  nlohmann::json diversity = nlohmann::json::object();  ///< the diversity settings used
  double joint_length = 0.0;   ///< rad, joint-space arc length
  double object_length = 0.0;  ///< m, length of the held object's path

  /// Joint configurations only.
  std::vector<Eigen::VectorXd> configurations() const;
};

/// Timing of a trajectory: joint-space speed (rad/s, Euclidean norm), capped so that no joint
/// exceeds `velocity_scale` times its velocity limit.
struct TimingOptions {
  double joint_speed = 0.5;
  double velocity_scale = 0.5;
};

/// Builds a trajectory from joint configurations: `count` waypoints evenly spaced in
/// joint-space arc length along the polyline through `path`, time stamps at constant speed
/// and the frames of every waypoint.
/// @pre path.size() >= 1, count >= 2
Trajectory make_trajectory(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& path, std::size_t count,
                           const TimingOptions& timing = {});

/// `count` configurations evenly spaced in joint-space arc length along the polyline through
/// `path`, its first and last configurations included.
/// @pre path.size() >= 1, count >= 2
std::vector<Eigen::VectorXd> resample_path(const std::vector<Eigen::VectorXd>& path, std::size_t count);

/// Builds a trajectory whose waypoints are exactly `configurations`, time-stamped at constant
/// joint-space speed, with the frames of every waypoint.
/// @pre configurations.size() >= 1
Trajectory trajectory_from_waypoints(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& configurations,
                                     const TimingOptions& timing = {});

/// Mean Euclidean distance (m) between the held object's positions at the same waypoint
/// index of two trajectories with the same number of waypoints: the diversity distance.
double object_path_distance(const Trajectory& a, const Trajectory& b);

/// Joint-space polyline length (rad) of a configuration sequence.
double joint_path_length(const std::vector<Eigen::VectorXd>& path);

/// Reads the trajectories of a trajectory-set document (docs/planning.md), or of candidates
/// planned elsewhere in a ROS format: a trajectory_msgs/JointTrajectory message, a
/// moveit_msgs/RobotTrajectory (its joint_trajectory), a list of either (ids jt00, jt01, ...), or
/// the coactive-joint-trajectories document `sample --format joint-trajectory` writes. A
/// message's joints are matched to the chain by name in any order; its positions are wrapped as
/// the robot wraps configurations and its times come from time_from_start. Of each trajectory
/// only `id`, the waypoints' `t` and `q` are read; every frame is recomputed from q by forward
/// kinematics, so sets written by other planners need no frames. The set's `scene` and `robot`
/// names are optional and, when present, must be strings naming the world's scene and robot.
/// @throws InputError naming the field: a `scene` or `robot` name other than the world's scene's
///         and robot's (or not a string), joint names that differ from the robot's, wrong joint
///         counts, values outside the limits, decreasing time stamps, duplicate ids
std::vector<Trajectory> trajectories_from_json(const JsonField& document, const CollisionWorld& world);

/// The trajectory-set file format (docs/planning.md).
nlohmann::json trajectory_to_json(const Trajectory& trajectory);
nlohmann::json trajectory_set_to_json(const std::string& scene, const RobotModel& robot,
                                      const std::vector<Trajectory>& trajectories, const nlohmann::json& info);

}  // namespace coactive
