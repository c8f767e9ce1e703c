#pragma once

// A robot's joint velocity and acceleration limits beyond its URDF's: a MoveIt
// joint_limits.yaml and a scene's per-joint values. Used by the robot loader only.

#include <vector>

#include "coactive/robot/robot_model.h"

namespace coactive::detail {

/// Sets `velocity` and `acceleration` of the chain joints from options.joint_limits_yaml
/// (MoveIt's format: joint_limits.NAME.{has_,max_}{velocity,acceleration}; joints off the chain
/// ignored), then from options.joint_limits (a name off the chain is bad input).
/// @throws InputError naming the file or the scene field for bad YAML, a value that is not a
///         positive number, or a scene entry for a joint that is not on the chain
void apply_joint_limits(std::vector<ChainJoint>& joints, const RobotLoadOptions& options);

}  // namespace coactive::detail
