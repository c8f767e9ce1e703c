// RobotModel::from_urdf (docs/robots.md): a URDF, with its SRDF when given, read into the arm
// chain's frames and joints, the locked values of the joints off the chain, the collision
// elements of every link and the landmark frames. It reads the URDF through urdfdom and builds
// the model's members only; the kinematics and the loading of files are in robot_model.cpp.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include <urdf_parser/urdf_parser.h>

#include "coactive/core/error.h"
#include "coactive/robot/robot_model.h"
#include "number_text.h"
#include "joint_limits.h"
#include "srdf_groups.h"
#include "urdf_messages.h"

namespace coactive {
namespace {

using detail::number_text;

constexpr double kPi = std::numbers::pi;

bool finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Pose to_pose(const urdf::Pose& pose) {
  Pose out = Pose::Identity();
  out.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

bool movable(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

Eigen::Vector3d unit_axis(const urdf::Joint& joint) {
  return Eigen::Vector3d(joint.axis.x, joint.axis.y, joint.axis.z).normalized();
}

/// k when `axis` is exactly +-e_k (forward kinematics then turns two columns), else -1.
int coordinate_axis(const Eigen::Vector3d& axis) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(axis[k]) == 1.0 && axis[(k + 1) % 3] == 0.0 && axis[(k + 2) % 3] == 0.0) return k;
  return -1;
}

/// Transform across `joint` at position `value`.
Pose joint_transform(const urdf::Joint& joint, double value) {
  Pose t = to_pose(joint.parent_to_joint_origin_transform);
  if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
    t.rotate(Eigen::AngleAxisd(value, unit_axis(joint)));
  } else if (joint.type == urdf::Joint::PRISMATIC) {
    t.translate(value * unit_axis(joint));
  }
  return t;
}

/// Rejects what urdfdom accepts but kinematics cannot use: NaN or infinite numbers, zero axes,
/// inverted limits, non-positive geometry sizes, planar and floating joints.
void validate_model(const urdf::ModelInterface& model, const std::string& source) {
  for (const auto& [name, joint] : model.joints_) {
    const std::string field = "joint '" + name + "'";
    const auto& origin = joint->parent_to_joint_origin_transform;
    double qx, qy, qz, qw;
    origin.rotation.getQuaternion(qx, qy, qz, qw);
    if (!finite(origin.position) || !std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) ||
        !std::isfinite(qw))
      throw InputError(source, field + " origin", "has a NaN or infinite number");
    if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR)
      throw InputError(source, field, "floating and planar joints are not supported in a robot arm model");
    if (!movable(*joint)) continue;
    const double largest = std::max({std::abs(joint->axis.x), std::abs(joint->axis.y), std::abs(joint->axis.z)});
    if (!finite(joint->axis) || !(largest > 1e-10) || largest > 1e10)
      throw InputError(source, field + " axis", "must be a finite, non-zero vector of moderate size");
    if (joint->type != urdf::Joint::CONTINUOUS) {
      if (!joint->limits) throw InputError(source, field + " limit", "a revolute or prismatic joint needs limits");
      if (!std::isfinite(joint->limits->lower) || !std::isfinite(joint->limits->upper))
        throw InputError(source, field + " limit", "has a NaN or infinite bound");
      if (std::abs(joint->limits->lower) > 1e6 || std::abs(joint->limits->upper) > 1e6)
        throw InputError(source, field + " limit", "bounds beyond 1e6 are not joint limits; use a continuous joint");
      if (joint->limits->lower > joint->limits->upper)
        throw InputError(
            source, field + " limit",
            "lower " + number_text(joint->limits->lower) + " exceeds upper " + number_text(joint->limits->upper));
    }
    if (joint->limits && (!std::isfinite(joint->limits->velocity) || joint->limits->velocity < 0))
      throw InputError(source, field + " limit velocity", "must be a finite, non-negative number");
  }
  // A URDF is a tree: from any link, the parent joints must reach a root. urdfdom accepts a
  // loop of joints hanging off no root; every walk up the model would then never end.
  for (const auto& [name, link] : model.links_) {
    std::size_t steps = 0;
    for (auto up = link->getParent(); up; up = up->getParent())
      if (++steps > model.links_.size()) {
        const std::string joint = link->parent_joint ? link->parent_joint->name : name;
        throw InputError(source, "joint '" + joint + "'",
                         "closes a kinematic loop through link '" + name + "': a URDF must be a tree");
      }
  }
  for (const auto& [name, link] : model.links_) {
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& collision = link->collision_array[k];
      const std::string field = "link '" + name + "' collision " + std::to_string(k);
      if (!collision->geometry) throw InputError(source, field, "has no geometry");
      if (!finite(collision->origin.position))
        throw InputError(source, field + " origin", "has a NaN or infinite number");
      const auto& geometry = *collision->geometry;
      bool ok = true;
      switch (geometry.type) {
        case urdf::Geometry::BOX: {
          const auto& d = static_cast<const urdf::Box&>(geometry).dim;
          ok = finite(d) && d.x > 0 && d.y > 0 && d.z > 0;
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(geometry);
          ok = std::isfinite(c.radius) && std::isfinite(c.length) && c.radius > 0 && c.length > 0;
          break;
        }
        case urdf::Geometry::SPHERE: {
          const double r = static_cast<const urdf::Sphere&>(geometry).radius;
          ok = std::isfinite(r) && r > 0;
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& s = static_cast<const urdf::Mesh&>(geometry).scale;
          ok = finite(s) && s.x > 0 && s.y > 0 && s.z > 0;
          break;
        }
      }
      if (!ok) throw InputError(source, field + " geometry", "sizes must be finite and positive");
    }
  }
}

std::string resolve_mesh(const std::string& uri, const RobotLoadOptions& options, const std::string& field) {
  if (const auto found = resolve_mesh_uri(uri, options.package_paths, options.urdf_directory)) return found->string();
  std::string searched;
  for (const auto& candidate : mesh_uri_candidates(uri, options.package_paths, options.urdf_directory))
    searched += (searched.empty() ? "" : ", ") + candidate.string();
  throw InputError(options.source, field,
                   "mesh '" + uri + "' not found" + (searched.empty() ? "" : " (searched: " + searched + ")") +
                       "; add its package root with --package-path or COACTIVE_PACKAGE_PATH");
}

Shape to_shape(const urdf::Geometry& geometry, const RobotLoadOptions& options, const std::string& field) {
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& d = static_cast<const urdf::Box&>(geometry).dim;
      return Box{Eigen::Vector3d(d.x, d.y, d.z)};
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      return Cylinder{c.radius, c.length};
    }
    case urdf::Geometry::SPHERE:
      return Sphere{static_cast<const urdf::Sphere&>(geometry).radius};
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      Mesh mesh;
      mesh.file = m.filename;
      mesh.resolved_path = resolve_mesh(m.filename, options, field);
      mesh.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      return mesh;
    }
  }
  throw InputError(options.source, field, "unknown geometry type");
}

std::string spec_field(const RobotLoadOptions& options, const std::string& sub) {
  if (!options.chain_field.empty() && sub.rfind("chain", 0) == 0) return options.chain_field;
  return options.spec_field.empty() ? sub : options.spec_field + "." + sub;
}

/// The URDF parsed: not a xacro file, nothing reported by urdfdom, and nothing kinematics cannot
/// use (validate_model).
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& urdf_xml, const RobotLoadOptions& options) {
  // A xacro file is a macro source, not a URDF: its unexpanded ${...} and $(find ...) would
  // otherwise surface as misleading mesh or geometry errors.
  if (urdf_xml.find("xmlns:xacro") != std::string::npos || urdf_xml.find("<xacro:") != std::string::npos)
    throw InputError(
        options.source, "",
        "is a xacro file, not a URDF: expand it first (xacro FILE.urdf.xacro > FILE.urdf, from ROS's xacro "
        "package) and give the expanded file");
  urdf::ModelInterfaceSharedPtr urdf;
  {
    detail::UrdfMessageCapture capture;
    urdf = urdf::parseURDF(urdf_xml);
    // urdfdom reports some errors (an unparsable collision element, say) and still returns a
    // model without the element: any error it reports is bad input.
    if (!urdf || !capture.errors().empty()) {
      const std::string detail = capture.errors();
      throw InputError(options.source, "", "not a valid URDF" + (detail.empty() ? std::string() : ": " + detail));
    }
  }
  validate_model(*urdf, options.source);
  return urdf;
}

/// The arm chain: the options' own, else the SRDF's planning group (`group_name` set to it),
/// else the robot's preset.
ChainSpec choose_chain(const urdf::ModelInterface& urdf, const RobotLoadOptions& options,
                       const std::optional<RobotPreset>& preset, const std::string& group_field,
                       std::string& group_name) {
  if (options.chain) {
    if (!options.group.empty())
      throw InputError(options.spec_source, group_field, "give either a chain or an SRDF group, not both");
    return *options.chain;
  }
  if (options.srdf)
    return detail::srdf_group_chain(*options.srdf, urdf, options.group, options.spec_source, group_field, group_name);
  if (preset) return preset->chain;
  throw InputError(options.spec_source, spec_field(options, "chain"),
                   "the robot '" + urdf.getName() + "' in " + options.source +
                       " has no built-in arm chain; name its base and tip links");
}

/// The chain's links from its base to its tip.
std::vector<urdf::LinkConstSharedPtr> chain_links(const urdf::ModelInterface& urdf, const ChainSpec& chain,
                                                  const RobotLoadOptions& options) {
  const auto base_link = urdf.getLink(chain.base);
  if (!base_link)
    throw InputError(options.spec_source, spec_field(options, "chain.base"),
                     "no link named '" + chain.base + "' in " + options.source);
  const auto tip_link = urdf.getLink(chain.tip);
  if (!tip_link)
    throw InputError(options.spec_source, spec_field(options, "chain.tip"),
                     "no link named '" + chain.tip + "' in " + options.source);

  // Path tip -> base through parent joints.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (auto link = urdf::LinkConstSharedPtr(tip_link); link; link = link->getParent()) {
    path.push_back(link);
    if (link->name == chain.base) break;
  }
  if (path.back()->name != chain.base)
    throw InputError(options.spec_source, spec_field(options, "chain"),
                     "link '" + chain.tip + "' is not below link '" + chain.base + "' in " + options.source);
  std::reverse(path.begin(), path.end());
  return path;
}

/// The arm chain as the model keeps it: its frames and movable joints, with what forward
/// kinematics skips per frame, and the frame of each chain link.
struct ArmChain {
  std::vector<ChainFrame> frames;
  std::vector<ChainJoint> joints;
  std::vector<signed char> coordinate_axis;
  std::vector<char> origin_turns;
  std::vector<char> origin_moves;
  std::map<std::string, std::size_t> frame_of_link;
  std::set<std::string> joint_names;  // the chain's movable joints
};

/// The movable joint of the URDF as a chain joint (continuous ones within [-pi, pi]).
ChainJoint chain_joint(const urdf::Joint& joint) {
  ChainJoint info;
  info.name = joint.name;
  info.type = joint.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
              : joint.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                      : JointType::kRevolute;
  if (info.continuous()) {
    info.lower = -kPi;
    info.upper = kPi;
  } else {
    info.lower = joint.limits->lower;
    info.upper = joint.limits->upper;
  }
  if (joint.limits) {
    info.velocity = joint.limits->velocity;
    info.effort = joint.limits->effort;
  }
  return info;
}

ArmChain read_chain(const std::vector<urdf::LinkConstSharedPtr>& path, const ChainSpec& chain,
                    const RobotLoadOptions& options) {
  ArmChain arm;
  for (std::size_t i = 0; i < path.size(); ++i) {
    arm.frame_of_link[path[i]->name] = i;
    ChainFrame frame;
    frame.link = path[i]->name;
    if (i > 0) {
      const auto& joint = *path[i]->parent_joint;
      if (joint.mimic)
        throw InputError(options.source, "joint '" + joint.name + "'",
                         "mimic joints inside the arm chain are not supported");
      frame.joint_name = joint.name;
      frame.origin = to_pose(joint.parent_to_joint_origin_transform);
      frame.group = arm.frames.back().group;
      if (movable(joint)) {
        arm.joint_names.insert(joint.name);
        frame.joint = static_cast<int>(arm.joints.size());
        frame.axis = unit_axis(joint);
        frame.group += 1;
        arm.joints.push_back(chain_joint(joint));
      }
    }
    arm.frames.push_back(frame);
    arm.coordinate_axis.push_back(static_cast<signed char>(coordinate_axis(frame.axis)));
    arm.origin_turns.push_back(frame.origin.linear() == Eigen::Matrix3d::Identity() ? 0 : 1);
    arm.origin_moves.push_back(frame.origin.translation() == Eigen::Vector3d::Zero() ? 0 : 1);
  }
  if (arm.joints.empty())
    throw InputError(options.spec_source, spec_field(options, "chain"),
                     "the chain " + chain.base + " -> " + chain.tip + " has no movable joint");
  return arm;
}

/// The options' locked values checked: each names a movable joint off the chain that mimics
/// no other, with a value within its limits.
void check_locked_joints(const urdf::ModelInterface& urdf, const RobotLoadOptions& options,
                         const std::set<std::string>& chain_joints) {
  for (const auto& [name, value] : options.locked_joints) {
    const auto joint = urdf.getJoint(name);
    const std::string field = spec_field(options, "locked_joints." + name);
    if (!joint) throw InputError(options.spec_source, field, "no joint named '" + name + "' in " + options.source);
    if (!movable(*joint)) throw InputError(options.spec_source, field, "joint '" + name + "' is fixed");
    if (chain_joints.count(name))
      throw InputError(options.spec_source, field, "joint '" + name + "' is on the arm chain; set it in robot.start");
    if (joint->mimic)
      throw InputError(options.spec_source, field,
                       "joint '" + name + "' mimics '" + joint->mimic->joint_name + "'; lock that joint instead");
    if (joint->type != urdf::Joint::CONTINUOUS &&
        (value < joint->limits->lower - 1e-12 || value > joint->limits->upper + 1e-12))
      throw InputError(options.spec_source, field,
                       "value " + number_text(value) + " is outside the joint limits [" +
                           number_text(joint->limits->lower) + ", " + number_text(joint->limits->upper) + "]");
  }
}

/// The locked value of a movable joint off the chain: explicit, else preset, else 0 within
/// limits; a mimic joint follows its master's.
struct LockedValues {
  const urdf::ModelInterface& urdf;
  const RobotLoadOptions& options;
  const std::optional<RobotPreset>& preset;
  const std::set<std::string>& chain_joints;

  double of(const urdf::Joint& joint, int depth = 0) const {
    if (joint.mimic) {
      const auto master = urdf.getJoint(joint.mimic->joint_name);
      if (!master || depth > 16 || chain_joints.count(master->name) || !movable(*master))
        throw InputError(options.source, "joint '" + joint.name + "' mimic",
                         "mimics '" + joint.mimic->joint_name + "', which is missing, fixed, on the chain or cyclic");
      return joint.mimic->multiplier * of(*master, depth + 1) + joint.mimic->offset;
    }
    if (const auto it = options.locked_joints.find(joint.name); it != options.locked_joints.end()) return it->second;
    if (preset)
      if (const auto it = preset->locked_joints.find(joint.name); it != preset->locked_joints.end()) return it->second;
    if (joint.type == urdf::Joint::CONTINUOUS) return 0.0;
    return std::clamp(0.0, joint.limits->lower, joint.limits->upper);
  }
};

/// Where a link is: static links (frame -1) at a world pose, links below a moving chain frame
/// at an offset from that frame.
struct Placement {
  int frame;
  Pose offset;
};

/// Every link placed, from the root at `base_pose`; the values of the movable joints crossed
/// off the chain go to `locked`.
std::map<std::string, Placement> place_links(const urdf::ModelInterface& urdf, const ArmChain& arm,
                                             const Pose& base_pose, const LockedValues& locked_values,
                                             std::map<std::string, double>& locked) {
  std::map<std::string, Placement> placement;
  // Depth first with an explicit stack: a URDF's tree may be arbitrarily deep.
  std::vector<std::pair<const urdf::Link*, Placement>> pending{{urdf.getRoot().get(), {-1, base_pose}}};
  while (!pending.empty()) {
    const auto [link, here] = pending.back();
    pending.pop_back();
    placement[link->name] = here;
    for (const auto& joint : link->child_joints) {
      const auto child = urdf.getLink(joint->child_link_name);
      if (!child) continue;
      const auto it = arm.frame_of_link.find(child->name);
      if (it != arm.frame_of_link.end() && it->second > 0) {  // the chain continues through this joint
        pending.push_back({child.get(), {static_cast<int>(it->second), Pose::Identity()}});
        continue;
      }
      const double value = movable(*joint) ? locked_values.of(*joint, 0) : 0.0;
      if (movable(*joint)) locked[joint->name] = value;
      pending.push_back({child.get(), {here.frame, here.offset * joint_transform(*joint, value)}});
    }
  }
  return placement;
}

/// The collision elements of every placed link, in the order of the links' names.
std::vector<LinkCollision> link_collisions(const urdf::ModelInterface& urdf,
                                           const std::map<std::string, Placement>& placement,
                                           const std::vector<ChainFrame>& frames, const RobotLoadOptions& options) {
  std::vector<LinkCollision> collisions;
  for (const auto& [link_name, where] : placement) {
    const auto link = urdf.getLink(link_name);
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& collision = *link->collision_array[k];
      LinkCollision element;
      element.link = link_name;
      element.label = link_name + "[" + std::to_string(k) + "]";
      element.shape = to_shape(*collision.geometry, options, "link '" + link_name + "' collision " + std::to_string(k));
      element.frame = where.frame;
      element.offset = where.offset * to_pose(collision.origin);
      element.group = where.frame < 0 ? 0 : frames[static_cast<std::size_t>(where.frame)].group;
      collisions.push_back(std::move(element));
    }
  }
  return collisions;
}

/// A landmark frame: the named link of the chain, else the link moved by `fallback_joint`
/// (at most the last joint). `which` names the landmark in messages.
std::size_t landmark_frame(const ArmChain& arm, const ChainSpec& chain, const RobotLoadOptions& options,
                           const std::vector<ChainFrame>& frames, std::size_t joint_count, const std::string& link,
                           std::size_t fallback_joint, const char* which) {
  if (link.empty()) {
    const std::size_t joint = std::min(fallback_joint, joint_count - 1);
    for (std::size_t i = 0; i < frames.size(); ++i)
      if (frames[i].joint == static_cast<int>(joint)) return i;
    return std::size_t{0};
  }
  const auto it = arm.frame_of_link.find(link);
  if (it == arm.frame_of_link.end())
    throw InputError(options.spec_source, spec_field(options, std::string("landmarks.") + which),
                     "link '" + link + "' is not on the chain " + chain.base + " -> " + chain.tip);
  return it->second;
}

}  // namespace

RobotModel RobotModel::from_urdf(const std::string& urdf_xml, const RobotLoadOptions& options) {
  const urdf::ModelInterfaceSharedPtr urdf = parse_urdf(urdf_xml, options);
  if (options.arm != "right" && options.arm != "left")
    throw InputError(options.spec_source, spec_field(options, "arm"), "expected \"right\" or \"left\"");

  RobotModel model;
  model.name_ = urdf->getName();
  model.source_ = options.source;
  model.arm_ = options.arm;
  model.base_pose_ = options.base_pose;

  const auto preset = robot_preset(model.name_, options.arm);
  const std::string group_field = options.group_field.empty() ? spec_field(options, "group") : options.group_field;
  if (!options.group.empty() && !options.srdf)
    throw InputError(options.spec_source, group_field, "a planning group needs the robot's SRDF");
  if (options.srdf) {
    model.srdf_source_ = options.srdf->source;
    model.allowed_ = detail::srdf_disabled_pairs(*options.srdf, *urdf, options.source);
  }
  const ChainSpec chain = choose_chain(*urdf, options, preset, group_field, model.group_);
  ArmChain arm = read_chain(chain_links(*urdf, chain, options), chain, options);
  model.frames_ = std::move(arm.frames);
  model.joints_ = std::move(arm.joints);
  detail::apply_joint_limits(model.joints_, options);
  model.coordinate_axis_ = std::move(arm.coordinate_axis);
  model.origin_turns_ = std::move(arm.origin_turns);
  model.origin_moves_ = std::move(arm.origin_moves);

  // Locked values for every movable joint off the chain; every link placed.
  check_locked_joints(*urdf, options, arm.joint_names);
  const LockedValues locked_values{*urdf, options, preset, arm.joint_names};
  const std::map<std::string, Placement> placement =
      place_links(*urdf, arm, options.base_pose, locked_values, model.locked_);
  // Frame 0 is static; everything placed relative to it stays in world coordinates.
  model.chain_base_pose_ = placement.at(chain.base).offset;
  model.collisions_ = link_collisions(*urdf, placement, model.frames_, options);

  // Landmark frames: named links of the chain, else the links moved by joints 2, ceil(n/2) and n-1.
  const std::size_t n = model.joints_.size();
  const LandmarkSpec& landmarks = options.landmarks;
  model.shoulder_ =
      landmark_frame(arm, chain, options, model.frames_, n, landmarks.shoulder, n >= 2 ? 1 : 0, "shoulder");
  model.elbow_ = landmark_frame(arm, chain, options, model.frames_, n, landmarks.elbow, (n - 1) / 2, "elbow");
  model.wrist_ = landmark_frame(arm, chain, options, model.frames_, n, landmarks.wrist, n >= 2 ? n - 2 : 0, "wrist");
  if (options.srdf) model.named_states_ = detail::srdf_named_states(*options.srdf, model);
  model.default_start_ = model.middle_configuration();
  const bool preset_chain =
      preset &&
      (!options.chain || (options.chain->base == preset->chain.base && options.chain->tip == preset->chain.tip));
  if (preset_chain && preset->ready.size() == n) {
    model.default_start_ = Eigen::Map<const Eigen::VectorXd>(preset->ready.data(), static_cast<Eigen::Index>(n));
  }
  return model;
}

}  // namespace coactive
