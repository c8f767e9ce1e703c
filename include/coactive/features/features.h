#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/collision/collision_world.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// Options of the trajectory features (docs/features.md).
struct FeatureOptions {
  /// A waypoint is joined to a scene object in the object-object graph when the held object
  /// is closer than this (m) or the object lies below it.
  double edge_distance = 0.2;
  /// Clearances with no such surface (infinite) and larger ones are capped at this (m).
  double distance_cap = 1.0;
  int part_window = 8;        ///< samples per spectrogram window, within a third of the trajectory
  int part_hop = 2;           ///< samples between windows
  int vertical_window = 16;   ///< window of the whole-trajectory vertical-distance spectrogram
  int vertical_hop = 4;
  /// phi_E reads the waypoints' quantities at this many instants evenly spaced in time over the
  /// trajectory (linear interpolation between waypoints), whatever their number and timing.
  std::size_t time_samples = 50;
};

/// One dimension of phi = [phi_O; phi_E].
struct FeatureInfo {
  std::size_t index = 0;
  std::string group;  ///< "object-object", "arm", "object", "object-environment"
  int part = -1;      ///< 0, 1, 2: the third of the trajectory in time; -1: the whole trajectory
  std::string name;   ///< unique, e.g. "oo.fragile-liquid.dz", "arm.p1.wrist_r_max"
  std::string meaning;
  std::string unit;
  std::string computation;
};

/// The dimension table: 4 M^2 object-object features for M attributes (block of attribute
/// pair (p, q) at 4 (p M + q)), then 75 phi_E features (arm 27, object 28,
/// object-environment 20). docs/features.md is generated from it.
std::vector<FeatureInfo> feature_table(const AttributeVocabulary& vocabulary);

/// Sizes of the two blocks.
std::size_t object_feature_count(const AttributeVocabulary& vocabulary);
constexpr std::size_t kEnvironmentFeatureCount = 75;

/// The distance queries of one waypoint: the held object at `object_pose` against every object
/// with attributes that could make an edge (bounds within edge_distance or below) and every
/// surface, and the clearances derived from them. Most of the features' time goes here.
struct WaypointGeometry {
  std::vector<ObjectDistance> distances;
  Clearance clearance;
};
WaypointGeometry waypoint_geometry(const CollisionWorld& world, const Pose& object_pose, const FeatureOptions& options,
                                   CollisionWorkspace& workspace);

/// phi(x, y) of one trajectory in its scene. The trajectory's waypoints carry the frames.
/// @pre the trajectory has at least 1 waypoint, non-decreasing time stamps, and
///      options.time_samples >= 3
Eigen::VectorXd trajectory_features(const CollisionWorld& world, const Trajectory& trajectory,
                                    const FeatureOptions& options, CollisionWorkspace& workspace);

/// phi for a whole candidate set, in parallel (threads: 0 = all cores); row i is trajectory i.
/// Deterministic whatever the thread count.
Eigen::MatrixXd candidate_features(const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                                   const FeatureOptions& options, std::size_t threads = 0);

/// Cylindrical coordinates (r, theta, z) of `point` about `origin`, in the axes of `frame`
/// (z its third axis, theta measured from its first axis).
Eigen::Vector3d cylindrical(const Eigen::Vector3d& point, const Eigen::Vector3d& origin, const Eigen::Matrix3d& frame);

}  // namespace coactive
