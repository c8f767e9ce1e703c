#pragma once

#include <cstddef>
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
  Eigen::VectorXd qd;   ///< joint velocities (rad/s or m/s) at t
  Eigen::VectorXd qdd;  ///< joint accelerations (rad/s^2 or m/s^2) at t
  Pose object = Pose::Identity();  ///< held object
  Pose tool = Pose::Identity();
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
};

/// A candidate trajectory y: waypoints evenly spaced in joint-space arc length (the sampler's;
/// other sources' as they come), timed within the robot's joint limits from rest to rest, each
/// waypoint with its time, velocities and accelerations (docs/planning.md, *Time stamps*).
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

/// How a path is timed (docs/planning.md, *Executable trajectories*).
struct TimeParameterizationOptions {
  /// Used when the URDF gives a joint no velocity limit (rad/s or m/s).
  double default_velocity = 1.0;
  /// The acceleration limit of a joint whose robot gives none (a URDF cannot; the robot's
  /// joint limits may, RobotModel): rad/s^2 or m/s^2.
  double acceleration = 1.5;
  /// The largest joint-space speed (rad/s): the Euclidean norm of the joint velocities, as the
  /// candidates' constant-speed timing had it; a bound beside the joints' own limits.
  double joint_speed = 0.5;
  double velocity_scale = 1.0;      ///< in (0, 1]: the share of the velocity limits used
  double acceleration_scale = 1.0;  ///< in (0, 1]: the share of the acceleration limits used
  std::size_t grid_per_segment = 8; ///< path grid points per waypoint interval (the reachability analysis)
  double sample_period = 0.01;      ///< s between output samples (the last one ends at the duration)
  /// m: how far the tool frame's origin may stray from the waypoints' polyline (the path that
  /// was checked for collisions); the Trajectory overload subdivides the waypoint intervals
  /// (2, 4, 8, 16 pieces) until it holds and reports what it reached.
  double tool_tolerance = 0.001;
};

/// Builds a trajectory from joint configurations: `count` waypoints evenly spaced in
/// joint-space arc length along the polyline through `path`, the frames of every waypoint, timed
/// by time_trajectory.
/// @pre path.size() >= 1, count >= 2
/// @throws InputError as time_trajectory
Trajectory make_trajectory(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& path, std::size_t count,
                           const TimeParameterizationOptions& timing = {});

/// `count` configurations evenly spaced in joint-space arc length along the polyline through
/// `path`, its first and last configurations included.
/// @pre path.size() >= 1, count >= 2
std::vector<Eigen::VectorXd> resample_path(const std::vector<Eigen::VectorXd>& path, std::size_t count);

/// Builds a trajectory whose waypoints are exactly `configurations`, with the frames of every
/// waypoint, timed by time_trajectory.
/// @pre configurations.size() >= 1
/// @throws InputError as time_trajectory
Trajectory trajectory_from_waypoints(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& configurations,
                                     const TimeParameterizationOptions& timing = {});

/// The same without timing: every `t` 0, no velocities or accelerations, duration 0. For
/// trajectories still to be checked; time_trajectory times those kept.
/// @pre configurations.size() >= 1
Trajectory untimed_trajectory(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& configurations);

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
/// the robot wraps configurations and its times come from time_from_start; when some point lacks
/// velocities or accelerations the message is timed by time_trajectory under `timing` (its own
/// times are then replaced), otherwise its velocities and accelerations are kept. Of each
/// trajectory of a set only `id`, the waypoints' `t`, `q` and, when given, `qd` and `qdd` are
/// read (a set is taken as timed); every frame is recomputed from q by forward
/// kinematics, so sets written by other planners need no frames. The set's `scene` and `robot`
/// names are optional and, when present, must be strings naming the world's scene and robot.
/// @throws InputError naming the field: a `scene` or `robot` name other than the world's scene's
///         and robot's (or not a string), joint names that differ from the robot's, wrong joint
///         counts, values outside the limits, decreasing time stamps, duplicate ids
std::vector<Trajectory> trajectories_from_json(const JsonField& document, const CollisionWorld& world,
                                               const TimeParameterizationOptions& timing = {});

/// The trajectory-set file format (docs/planning.md).
nlohmann::json trajectory_to_json(const Trajectory& trajectory);
nlohmann::json trajectory_set_to_json(const std::string& scene, const RobotModel& robot,
                                      const std::vector<Trajectory>& trajectories, const nlohmann::json& info);

}  // namespace coactive
