#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/planning/trajectory.h"
#include "coactive/robot/robot_model.h"

namespace coactive {

/// Joint velocity and acceleration limits (rad/s, rad/s^2; m/s, m/s^2 for prismatic joints),
/// one entry per chain joint.
struct JointLimits {
  Eigen::VectorXd velocity;
  Eigen::VectorXd acceleration;
  double joint_speed = std::numeric_limits<double>::infinity();  ///< bound on the norm of the velocities
};

/// The limits a robot's chain has under `options`: each joint's velocity and acceleration
/// limits (ChainJoint: the URDF's velocity, the robot's joint limits), options' defaults where
/// it has none, each times its scale; and the joint-space speed bound.
/// @throws InputError naming the option for a non-positive or non-finite limit or scale
JointLimits joint_limits(const RobotModel& robot, const TimeParameterizationOptions& options);

/// Checks timing options against a robot before any work: joint_limits' checks, and a positive
/// finite sample period.
/// @throws InputError naming the option
void check_timing_options(const RobotModel& robot, const TimeParameterizationOptions& options);

/// One sample of a timed trajectory.
struct TimedSample {
  double t = 0.0;  ///< s from the start
  Eigen::VectorXd position, velocity, acceleration;
  double path = 0.0;  ///< joint-space arc length of the waypoints' polyline at this sample (rad)
};

/// A path timed within joint limits, from rest to rest.
struct TimedTrajectory {
  std::vector<TimedSample> samples;  ///< every sample_period, the last at `duration`
  /// The state where the timed path passes each given waypoint, in their order (repeated
  /// waypoints share one): its time, the configuration unwrapped as timed, its velocity, and the
  /// acceleration of the grid interval ahead of it (behind it, for the last).
  std::vector<TimedSample> waypoints;
  double duration = 0.0;             ///< s
  /// The time scaling applied after the reachability analysis so that no sample exceeds a
  /// limit (1: none needed).
  double time_scale = 1.0;
  /// The largest distance (m) between the tool frame's origin at a sample and on the
  /// waypoints' polyline at the same arc length (the path that was checked for collisions):
  /// filled by the Trajectory overload, 0 otherwise.
  double max_tool_deviation = 0.0;
};

/// Times the path through `waypoints` (joint configurations) as fast as the limits allow,
/// starting and ending at rest with continuous velocity: a cubic spline through the waypoints
/// in joint-space arc length (with zero slope at both ends), timed by reachability analysis
/// on a grid along it (TOPP-RA: Pham and Pham, "A new approach to time-optimal path
/// parameterization based on reachability analysis", IEEE T-RO 2018), then checked at every
/// output sample and slowed down uniformly when a sample exceeds a limit. Continuous joints
/// are unwrapped (no step of more than pi between waypoints). Consecutive identical waypoints
/// are merged; a single configuration gives one sample at rest.
/// @pre every waypoint has limits.velocity.size() entries
/// @throws InputError naming "waypoints" for no waypoints or non-finite values
TimedTrajectory time_parameterize(const std::vector<Eigen::VectorXd>& waypoints, const JointLimits& limits,
                                  const TimeParameterizationOptions& options = {},
                                  const std::vector<bool>& continuous = {});

/// A trajectory's waypoints timed by time_parameterize for its robot's limits, the waypoint
/// intervals subdivided along the polyline until the tool is within options.tool_tolerance of
/// it (at most 16 pieces; max_tool_deviation says what was reached).
TimedTrajectory time_parameterize(const Trajectory& trajectory, const RobotModel& robot,
                                  const TimeParameterizationOptions& options = {});

/// Times a trajectory's waypoints in place: the path through them timed by time_parameterize
/// within the robot's joint limits under `timing`, from rest to rest; each waypoint gets the time
/// the timed path passes it, and its velocities and accelerations there; `duration` the timed
/// path's. The waypoints' configurations and frames stay as they are.
/// @throws InputError naming the option for bad limits or scales, or a path that would last
///         beyond kMaxTrajectoryDuration
void time_trajectory(Trajectory& trajectory, const RobotModel& robot, const TimeParameterizationOptions& timing = {});

/// The largest |velocity| / limit and |acceleration| / limit over the samples, measured by
/// finite differences of the positions (central differences; one-sided at the ends), and the
/// samples' own velocities and accelerations: a check independent of how they were computed.
struct LimitCheck {
  double velocity_ratio = 0.0;      ///< from finite differences of the positions
  double acceleration_ratio = 0.0;  ///< from finite differences of the positions
  double reported_velocity_ratio = 0.0;
  double reported_acceleration_ratio = 0.0;
  double joint_speed_ratio = 0.0;  ///< the norm of the velocities over joint_speed, both ways, the larger
};
LimitCheck check_limits(const TimedTrajectory& timed, const JointLimits& limits);

}  // namespace coactive
