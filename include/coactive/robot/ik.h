#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/core/pose.h"
#include "coactive/robot/robot_model.h"

namespace coactive {

/// Options of inverse kinematics. Tolerances apply to the error between FK(q) and the target.
struct IkOptions {
  int max_attempts = 60;                ///< random restarts, the initial guess counting as one
  int max_iterations = 400;             ///< Levenberg-Marquardt iterations per attempt
  double position_tolerance = 1e-9;     ///< m
  double orientation_tolerance = 1e-9;  ///< rad
  std::uint64_t seed = 1;               ///< seeds the restarts
  std::optional<Eigen::VectorXd> initial_guess;  ///< tried first (e.g. the start configuration)
};

/// Outcome of an IK query. `q` is set when `success`.
struct IkResult {
  bool success = false;
  Eigen::VectorXd q;
  double position_error = 0.0;     ///< m, of the best attempt
  double orientation_error = 0.0;  ///< rad, of the best attempt
  int attempts = 0;
  int rejected = 0;     ///< attempts that reached the pose but were refused by `accept`
  std::string reason;   ///< why it failed, for the user
};

/// Levenberg-Marquardt IK (KDL's ChainIkSolverPos_LMA) with seeded random restarts, joint
/// limits enforced (revolute solutions are shifted by 2*pi into the limits where possible),
/// and an acceptance test for everything else (typically: collision-free). Holds KDL solver
/// state, so use one solver per thread.
class IkSolver {
 public:
  explicit IkSolver(const RobotModel& model);
  ~IkSolver();
  IkSolver(const IkSolver&) = delete;
  IkSolver& operator=(const IkSolver&) = delete;

  /// A configuration whose tool frame reaches `tool_target` (world frame).
  IkResult solve(const Pose& tool_target, const IkOptions& options = {},
                 const std::function<bool(const Eigen::VectorXd&)>& accept = {});

  /// Up to `count` solutions, each at least `min_separation` (rad, max-norm) from the others,
  /// from at most `options.max_attempts` attempts.
  std::vector<Eigen::VectorXd> solve_many(const Pose& tool_target, std::size_t count, double min_separation,
                                          const IkOptions& options = {},
                                          const std::function<bool(const Eigen::VectorXd&)>& accept = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coactive
