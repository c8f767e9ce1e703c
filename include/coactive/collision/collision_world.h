#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "coactive/core/pose.h"
#include "coactive/core/scene.h"
#include "coactive/robot/robot_model.h"

namespace coactive {

/// Options of the collision world (docs/collision.md).
struct CollisionOptions {
  /// Penetration up to this depth (m) counts as touching, not colliding: an object resting
  /// on a table is not in collision with it.
  double contact_tolerance = 1e-4;
  /// Number of seeded random configurations used to find link pairs that collide in every
  /// configuration (nested geometry at a joint); such pairs, and pairs in contact in the zero
  /// configuration (clamped into the limits), are excluded from self-collision.
  int always_colliding_samples = 20;
  std::uint64_t seed = 7;
  /// Configuration queries test each pair's oriented bounding boxes and bounding spheres
  /// before FCL's narrow phase and skip the pairs they separate. false: FCL decides every pair
  /// whose axis-aligned bounds overlap (the same verdicts, slower; the tests' reference).
  bool bounding_volume_tests = true;
  /// Pairs whose motion depends on at most two joints and that are proven apart over those
  /// joints' whole ranges (docs/collision.md, *Pairs apart within the limits*) are left out of
  /// every query. false: every pair is tested (the same verdicts within the joint limits).
  bool certify_apart_pairs = true;
};

/// Two things in contact deeper than the tolerance. Names are scene object names, robot
/// collision labels ("<link>[k]") or the manipulated object's name.
struct Contact {
  std::string first;
  std::string second;
  double depth = 0.0;  ///< m, penetration depth (> contact_tolerance)
};

/// Distance from the held object to one scene object.
struct ObjectDistance {
  std::size_t object = 0;     ///< index into Scene::objects
  double distance = 0.0;      ///< m; negative is the penetration depth
  Eigen::Vector3d on_held = Eigen::Vector3d::Zero();    ///< nearest point on the held object, world
  Eigen::Vector3d on_object = Eigen::Vector3d::Zero();  ///< nearest point on the scene object, world
  bool below = false;  ///< the object lies vertically below the held object (docs/collision.md)
  /// Vector from the held object's nearest point to the scene object's (its x, y, z
  /// projections are the paper's object-object features).
  Eigen::Vector3d vector() const { return on_object - on_held; }
};

/// Clearances of the held object to the support surfaces of the scene (docs/collision.md).
/// Absent surfaces leave the value infinite and the index empty.
struct Clearance {
  double vertical = std::numeric_limits<double>::infinity();  ///< m, bottom of object to top of surface below
  std::optional<std::size_t> vertical_surface;
  double horizontal = std::numeric_limits<double>::infinity();  ///< m, to surfaces beside the object
  std::optional<std::size_t> horizontal_surface;
  double table = std::numeric_limits<double>::infinity();  ///< m, to the scene's table
};

/// Work done by CollisionWorld::segment_is_valid on one workspace since it was created.
struct SegmentCheckCounters {
  std::size_t segments = 0;
  std::size_t configurations = 0;    ///< configurations tested for validity (segment ends included)
  std::size_t distance_queries = 0;  ///< FCL distance queries made to certify stretches
};

class CollisionWorld;

// Internal parts of the collision world (src/collision/collision_parts.h).
struct CheckedPair;
struct PairGroups;

/// Per-thread scratch space for queries: FCL objects of the moving links and the held object,
/// and FK frames. Create one per thread with CollisionWorld::make_workspace().
class CollisionWorkspace {
 public:
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  CollisionWorkspace& operator=(CollisionWorkspace&&) noexcept;
  /// Chain frames computed by the last configuration query.
  const std::vector<Pose>& frames() const;
  const SegmentCheckCounters& segment_counters() const;

 private:
  friend class CollisionWorld;
  struct Impl;
  explicit CollisionWorkspace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The robot arm, the object it holds and the scene, in FCL (it keeps its own copies of the scene
/// and the robot model). Read-only after construction and shared by threads; each thread queries through its own CollisionWorkspace.
///
/// Checked pairs: every moving robot link and the held object against every scene object and
/// the static robot body; moving links against each other and the body unless adjacent
/// (rigid groups one joint apart), always colliding, or allowed by the scene; the held object
/// against every moving link except those rigidly attached to the tool.
class CollisionWorld {
 public:
  /// @throws InputError for unreadable meshes or allowed-collision pairs naming unknown links
  CollisionWorld(const Scene& scene, const RobotModel& robot, const CollisionOptions& options = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  const Scene& scene() const { return scene_; }
  const RobotModel& robot() const { return robot_; }
  const CollisionOptions& options() const { return options_; }
  CollisionWorkspace make_workspace() const;

  /// World pose of the held object when the tool frame is at `tool`.
  Pose held_pose(const Pose& tool) const { return tool * scene_.manipulated.grasp; }
  /// World pose of the tool frame that puts the held object at its goal.
  Pose goal_tool_pose() const { return scene_.manipulated.goal * scene_.manipulated.grasp.inverse(); }

  /// True when `q` is within limits and nothing is in contact deeper than the tolerance.
  bool is_valid(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const;
  /// Forward kinematics of `q` into the workspace: its chain frames, as is_valid computes them.
  const std::vector<Pose>& compute_frames(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const;
  /// is_valid(q) when the workspace already holds the frames of `q` (compute_frames(q) was the
  /// last configuration query): tests on the frames alone can run before the collision tests.
  bool is_valid_with_frames(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const;
  /// True when every configuration on the straight joint-space segment from `from` to `to`
  /// (linear interpolation of the joint values) is valid, as is_valid judges it.
  ///
  /// Stretches are certified free from the clearances at their ends (docs/collision.md): for
  /// every checked pair, the distances at the two ends must exceed together a bound of how far
  /// the pair's elements can move relative to each other between them, computed from the joint
  /// steps and the chain's lengths. Stretches that cannot be certified are halved until no
  /// uncertified pair moves more than `max_relative_motion` (m) and no joint more than
  /// `max_joint_step` (rad or m) between tested configurations, every one of which must be
  /// valid. The end configurations of the previous call are remembered by the workspace, so
  /// the consecutive segments of a path test their shared configuration once.
  /// @throws std::invalid_argument unless both resolutions are positive
  bool segment_is_valid(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double max_joint_step,
                        double max_relative_motion, CollisionWorkspace& workspace) const;
  /// Every contact at `q` (empty when valid), for reporting.
  std::vector<Contact> contacts(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const;
  /// Contacts of the static robot body (links off the arm chain) with the scene objects.
  std::vector<Contact> body_contacts() const;
  /// Contacts of the held object alone at `held_pose` with the scene objects (no robot).
  std::vector<Contact> held_object_contacts(const Pose& held_pose, CollisionWorkspace& workspace) const;

  /// Distance and nearest points from the held object at `held_pose` to every scene object, or
  /// only to the objects i with `wanted[i]` true.
  std::vector<ObjectDistance> object_distances(const Pose& held_pose, CollisionWorkspace& workspace,
                                               const std::vector<bool>* wanted = nullptr) const;
  /// Vertical, horizontal and table clearances of the held object at `held_pose`. `known`, the
  /// result of object_distances at the same pose covering every surface, saves the queries.
  Clearance clearance(const Pose& held_pose, CollisionWorkspace& workspace,
                      const std::vector<ObjectDistance>* known = nullptr) const;
  /// Smallest distance (m) between the arm's moving links or the held object and the scene
  /// objects at `q`, with the names of the closest pair.
  std::pair<double, Contact> arm_clearance(const Eigen::VectorXd& q, CollisionWorkspace& workspace) const;

  /// Robot link pairs excluded from self-collision because they collide in every sampled
  /// configuration or in the zero configuration (besides adjacent ones).
  const std::vector<std::pair<std::string, std::string>>& always_colliding_pairs() const {
    return always_colliding_names_;
  }

  /// Pairs (a moving link with another moving link, the static body or a scene object) left
  /// out of every query because they are proven apart anywhere within the joint limits.
  const std::vector<std::pair<std::string, std::string>>& apart_within_limits_pairs() const { return apart_names_; }

  /// World bounds of scene object `index`.
  const Eigen::AlignedBox3d& object_bounds(std::size_t index) const;

 private:
  struct Data;
  // Construction steps, in order (src/collision/collision_world.cpp, collision_pairs.cpp).
  void add_elements();
  std::set<std::pair<std::string, std::string>> allowed_link_pairs() const;
  void choose_pairs(const std::set<std::pair<std::string, std::string>>& allowed);
  void drop_always_colliding_pairs();
  void place_static_bounds();
  void group_checked_pairs(PairGroups& groups);
  bool apart_within_limits(CollisionWorkspace& scratch, const Eigen::VectorXd& rest, const CheckedPair& pair,
                           const Eigen::RowVectorXd& row) const;
  void build_frame_groups();
  void build_body_clusters();
  void finish_pair_groups(const PairGroups& groups);
  /// True on contact; fills `contacts` with all of them when given, else stops at the first.
  /// `frames_ready`: the workspace's frames are already those of `q`.
  bool check(const Eigen::VectorXd& q, CollisionWorkspace& workspace, std::vector<Contact>* contacts,
             bool frames_ready = false) const;
  // One configuration query's and one segment check's state and steps
  // (src/collision/collision_queries.cpp, collision_segments.cpp).
  struct ConfigurationCheck;
  struct SegmentCheck;
  Scene scene_;
  RobotModel robot_;
  CollisionOptions options_;
  std::unique_ptr<Data> data_;
  std::vector<std::pair<std::string, std::string>> always_colliding_names_;
  std::vector<std::pair<std::string, std::string>> apart_names_;
};

}  // namespace coactive
