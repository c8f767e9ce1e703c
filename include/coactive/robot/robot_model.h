#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "coactive/core/pose.h"
#include "coactive/core/random.h"
#include "coactive/core/scene.h"
#include "coactive/core/shape.h"
#include "coactive/robot/srdf.h"

namespace coactive {

enum class JointType { kRevolute, kContinuous, kPrismatic };

/// A movable joint of the arm chain. Continuous joints report bounds [-pi, pi] for sampling and
/// are otherwise unbounded: configurations are wrapped into that range.
struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  double lower = 0.0;     ///< rad or m
  double upper = 0.0;     ///< rad or m
  double velocity = 0.0;  ///< rad/s or m/s, 0 when the URDF gives none (or the joint limits' max_velocity)
  /// rad/s^2 or m/s^2 from the robot's joint limits (a URDF has none), 0 when none is known
  double acceleration = 0.0;
  double effort = 0.0;
  bool continuous() const { return type == JointType::kContinuous; }
};

/// `q` with each continuous joint j (continuous[j]; a shorter list leaves the rest) moved by a
/// whole number of turns to within pi of `reference`: the short way from `reference` to `q`.
Eigen::VectorXd nearest_turns(const Eigen::VectorXd& q, const Eigen::VectorXd& reference, const std::vector<bool>& continuous);

/// One link on the chain from the base link to the tip link. Frame i > 0 is placed relative
/// to frame i-1 by `origin` followed by the motion of `joint` (if any) about/along `axis`.
struct ChainFrame {
  std::string link;
  std::string joint_name;  ///< URDF joint that leads to this link (empty for frame 0)
  Pose origin = Pose::Identity();
  int joint = -1;  ///< index into joints(), -1 when the joint is fixed
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  int group = 0;  ///< number of movable chain joints between the base and this link
};

/// One collision element of the robot. Moving elements follow chain frame `frame` at the fixed
/// `offset`; static elements (frame == -1) sit at `offset` in the world.
struct LinkCollision {
  std::string link;
  std::string label;  ///< "<link>[<k>]", the k-th collision element of the link
  Shape shape;
  int frame = -1;
  Pose offset = Pose::Identity();
  int group = 0;  ///< rigid group: 0 for the body and the chain base, else ChainFrame::group
};

/// What to load and how: the arm chain, values of the joints that stay locked, where meshes
/// are found, and names used in error messages.
struct RobotLoadOptions {
  std::string source;  ///< URDF file name (or "<built-in pr2>") for messages
  std::string arm = "right";
  std::optional<ChainSpec> chain;  ///< default: the robot's preset for `arm`
  LandmarkSpec landmarks;
  std::map<std::string, double> locked_joints;
  Pose base_pose = Pose::Identity();
  /// Directories searched for `package://PKG/REST` as `DIR/PKG/REST`, then `DIR/REST`.
  std::vector<std::filesystem::path> package_paths;
  std::filesystem::path urdf_directory;  ///< relative mesh paths resolve against it
  std::string spec_source;  ///< scene file that asked for this robot, for messages
  std::string spec_field = "robot";
  std::string chain_field;  ///< names the chain in messages when it did not come from a scene (e.g. "--chain")
  /// A MoveIt semantic description of the robot: its planning group gives the chain (unless
  /// `chain` is set), its disabled collision pairs are allowed to touch, and its group states
  /// covering the chain become named start configurations (docs/robots.md).
  std::optional<SemanticRobotDescription> srdf;
  std::string group;        ///< the SRDF planning group used as the chain; empty: its only arm group
  std::string group_field;  ///< names the group in messages when it did not come from a scene (e.g. "--group")
  /// A MoveIt joint_limits.yaml (its text): max_velocity and max_acceleration of the chain's
  /// joints (entries for joints off the chain are ignored).
  std::optional<std::string> joint_limits_yaml;
  std::string joint_limits_source;  ///< that file's name, for messages
  /// Per chain joint, applied after the file's; a name that is not a chain joint is bad input.
  std::map<std::string, JointLimitSpec> joint_limits;
};

/// A robot arm read from URDF: the chain from a base link to a tool link, the collision
/// geometry of every link, and forward kinematics. Read-only after loading, so one model is
/// shared by every thread.
///
/// The world frame is the scene's; the URDF root sits at `base_pose()` in it (identity by
/// default, so frames are then expressed in the URDF root's frame). Movable joints off the
/// chain are locked at their configured values (docs/robots.md).
class RobotModel {
 public:
  /// @throws InputError for malformed URDF, unknown links, bad limits or missing meshes
  static RobotModel from_urdf(const std::string& urdf_xml, const RobotLoadOptions& options);
  /// Loads "pr2", "baxter", "panda" (built-in models) or a URDF file, with the SRDF the scene
  /// names (the built-in Panda has its own), as a scene asks for it.
  /// @throws InputError naming the scene field or the URDF file
  static RobotModel load(const RobotSpec& spec, const std::string& scene_source,
                         const std::vector<std::filesystem::path>& package_paths = {},
                         const std::string& chain_field = "", const std::string& group_field = "");
  /// Loads a built-in model ("pr2", "baxter", "panda") or a URDF file by path, with defaults;
  /// `srdf` (a file path) and `group` as a scene's robot.srdf and robot.group, named in messages
  /// as --srdf and --group.
  static RobotModel load(const std::string& model, const std::string& arm = "right",
                         const std::optional<ChainSpec>& chain = std::nullopt,
                         const std::vector<std::filesystem::path>& package_paths = {}, const std::string& srdf = "",
                         const std::string& group = "");

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  const std::string& arm() const { return arm_; }
  /// The SRDF planning group that gave the chain; empty when the chain came otherwise.
  const std::string& group() const { return group_; }
  /// Where the SRDF came from (empty without one).
  const std::string& srdf_source() const { return srdf_source_; }
  /// Link pairs the SRDF disables, each once; the collision world lets them touch.
  const std::vector<std::pair<std::string, std::string>>& allowed_collisions() const { return allowed_; }
  /// The SRDF's group states that give a value to every chain joint, in file order, as chain
  /// configurations.
  const std::vector<std::pair<std::string, Eigen::VectorXd>>& named_states() const { return named_states_; }
  /// The named state `name`, if there is one.
  std::optional<Eigen::VectorXd> named_state(const std::string& name) const;
  std::size_t dof() const { return joints_.size(); }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  std::vector<std::string> joint_names() const;
  const std::vector<ChainFrame>& frames() const { return frames_; }
  const std::vector<LinkCollision>& collisions() const { return collisions_; }
  const std::map<std::string, double>& locked_joints() const { return locked_; }
  const Pose& base_pose() const { return base_pose_; }
  /// Pose of the chain's base link in the world (fixed: all joints above it are locked).
  const Pose& chain_base_pose() const { return chain_base_pose_; }

  std::size_t tool_frame() const { return frames_.size() - 1; }
  std::size_t shoulder_frame() const { return shoulder_; }
  std::size_t elbow_frame() const { return elbow_; }
  std::size_t wrist_frame() const { return wrist_; }
  std::optional<std::size_t> frame_index(const std::string& link) const;

  /// Poses in the world of every chain frame, base first, tool last. `frames` is resized.
  /// @pre q.size() == dof()
  void forward_kinematics(const Eigen::VectorXd& q, std::vector<Pose>& frames) const;
  std::vector<Pose> forward_kinematics(const Eigen::VectorXd& q) const;
  /// World pose of the tool frame only.
  Pose tool_pose(const Eigen::VectorXd& q) const;

  /// True when every joint is within its limits (continuous joints always are), with `tolerance`.
  bool within_limits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;
  /// Wraps continuous joints into [-pi, pi).
  Eigen::VectorXd wrap(const Eigen::VectorXd& q) const;
  /// Uniform configuration within the limits.
  Eigen::VectorXd random_configuration(Rng& rng) const;
  /// Midpoint of the limits (0 for continuous joints).
  Eigen::VectorXd middle_configuration() const;
  /// Start configuration used when a scene gives none: the robot preset's ready pose for the
  /// built-in robots, else middle_configuration().
  const Eigen::VectorXd& default_start() const { return default_start_; }
  /// Validates a configuration read from input (count, finite values, limits).
  /// @throws InputError naming `source` and `field`
  Eigen::VectorXd checked_configuration(const std::vector<double>& values, const std::string& source,
                                        const std::string& field) const;

 private:
  RobotModel() = default;
  std::string name_;
  std::string source_;
  std::string arm_;
  std::string group_;
  std::string srdf_source_;
  std::vector<std::pair<std::string, std::string>> allowed_;
  std::vector<std::pair<std::string, Eigen::VectorXd>> named_states_;
  std::vector<ChainJoint> joints_;
  std::vector<ChainFrame> frames_;
  std::vector<signed char> coordinate_axis_;  // per frame: k when its joint's axis is exactly +-e_k, else -1
  std::vector<char> origin_turns_;            // per frame: its origin's rotation is not exactly the identity
  std::vector<char> origin_moves_;            // per frame: its origin's translation is not exactly zero
  std::vector<LinkCollision> collisions_;
  std::map<std::string, double> locked_;
  Pose base_pose_ = Pose::Identity();
  Pose chain_base_pose_ = Pose::Identity();
  std::size_t shoulder_ = 0, elbow_ = 0, wrist_ = 0;
  Eigen::VectorXd default_start_;
};

/// Chain and locked-joint defaults for robots known by their URDF name ("pr2", "baxter").
struct RobotPreset {
  ChainSpec chain;
  std::map<std::string, double> locked_joints;
  std::vector<double> ready;  ///< default start configuration of the preset chain
};
/// The preset of `robot_name` for `arm`, if the robot is known.
/// Where a mesh URI of a URDF may be, in the order searched: `package://PKG/REST` as
/// DIR/PKG/REST then DIR/REST for every DIR of `package_paths`, then for the URDF's directory
/// and its parent; `file://PATH` and plain paths as they are, relative ones against the URDF's
/// directory. The robot loader and the server's mesh route both use it.
std::vector<std::filesystem::path> mesh_uri_candidates(const std::string& uri,
                                                       const std::vector<std::filesystem::path>& package_paths,
                                                       const std::filesystem::path& urdf_directory);
/// The first of mesh_uri_candidates that is a regular file (absolute, normalised), if any.
std::optional<std::filesystem::path> resolve_mesh_uri(const std::string& uri,
                                                      const std::vector<std::filesystem::path>& package_paths,
                                                      const std::filesystem::path& urdf_directory);

std::optional<RobotPreset> robot_preset(const std::string& robot_name, const std::string& arm);

}  // namespace coactive
