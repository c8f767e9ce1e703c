#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "coactive/core/json_input.h"

namespace coactive {

/// A rigid transform. Units are metres; frames are right-handed with z up.
using Pose = Eigen::Isometry3d;

/// Largest |‖q‖ - 1| accepted for an input quaternion before it is normalised.
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// Largest |coordinate| (m) accepted for an input position.
inline constexpr double kMaxPositionMagnitude = 1e4;

/// Reads {"position": [x,y,z], "orientation": [qx,qy,qz,qw]}. "orientation" defaults to
/// identity only when the key is absent; a quaternion whose norm differs from 1 by more
/// than kQuaternionNormTolerance is rejected, otherwise it is normalised. Coordinates beyond
/// kMaxPositionMagnitude are rejected.
/// @throws InputError naming the field
Pose pose_from_json(const JsonField& field);

/// Writes a pose as {"position": [...], "orientation": [qx,qy,qz,qw]} with qw >= 0.
nlohmann::json pose_to_json(const Pose& pose);

/// Angle in radians of the rotation taking `a` to `b`, in [0, pi].
double rotation_distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace coactive
