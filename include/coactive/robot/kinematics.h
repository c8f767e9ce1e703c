#pragma once

#include <kdl/chain.hpp>

#include "coactive/robot/robot_model.h"

namespace coactive {

/// The arm chain as a KDL chain from the chain's base link to its tool link (poses relative to
/// the base link; the base link sits at RobotModel::chain_base_pose() in the world). Used by
/// the IK solver and as an independent forward kinematics reference in tests.
KDL::Chain to_kdl_chain(const RobotModel& model);

/// Conversions between KDL frames and poses.
Pose to_pose(const KDL::Frame& frame);
KDL::Frame to_kdl_frame(const Pose& pose);

}  // namespace coactive
