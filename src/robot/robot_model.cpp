#include "coactive/robot/robot_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>
#include <system_error>

#include <urdf_parser/urdf_parser.h>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/resources.h"
#include "srdf_groups.h"
#include "urdf_messages.h"

namespace coactive {
namespace {

constexpr double kPi = std::numbers::pi;

std::string number_text(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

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
        throw InputError(source, field + " limit",
                         "lower " + number_text(joint->limits->lower) + " exceeds upper " +
                             number_text(joint->limits->upper));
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
      if (!finite(collision->origin.position)) throw InputError(source, field + " origin", "has a NaN or infinite number");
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

}  // namespace

std::optional<RobotPreset> robot_preset(const std::string& robot_name, const std::string& arm) {
  const bool right = arm == "right";
  if (robot_name == "pr2") {
    const std::string p = right ? "r_" : "l_";
    const std::string o = right ? "l_" : "r_";
    RobotPreset preset;
    preset.chain = {"torso_lift_link", p + "gripper_tool_frame"};
    preset.locked_joints["torso_lift_joint"] = 0.2;
    // The other arm tucked in against the torso, out of the workspace.
    const std::vector<double> tucked_left = {0.06024, 1.248526, 1.789070, -1.683386, -1.7343417, -0.0962141, -0.0864407};
    const std::vector<double> tucked_right = {-0.023593, 1.1072800, -1.5566882, -2.12, -1.4175, -1.8417, 0.21436};
    const std::vector<std::string> joints = {"shoulder_pan_joint", "shoulder_lift_joint", "upper_arm_roll_joint",
                                             "elbow_flex_joint",   "forearm_roll_joint",  "wrist_flex_joint",
                                             "wrist_roll_joint"};
    const auto& tucked = right ? tucked_left : tucked_right;
    for (std::size_t i = 0; i < joints.size(); ++i) preset.locked_joints[o + joints[i]] = tucked[i];
    // Ready: the gripper level and pointing forward, 0.6 m in front of the base at shoulder
    // height, elbow down (mirrored for the left arm).
    preset.ready = {-0.898, -0.460, -2.265, -1.877, 2.783, -0.960, -0.591};
    if (!right)
      for (const std::size_t i : {0, 2, 4, 6}) preset.ready[i] = -preset.ready[i];
    return preset;
  }
  if (robot_name == "baxter") {
    const std::string p = right ? "right_" : "left_";
    const std::string o = right ? "left_" : "right_";
    RobotPreset preset;
    preset.chain = {p + "arm_mount", p + "gripper"};
    // The other arm tucked (Rethink's tuck pose), out of the workspace.
    const std::vector<double> tucked = right ? std::vector<double>{-1.0, -2.07, 3.0, 2.55, 0.0, 0.01, 0.0}
                                             : std::vector<double>{1.0, -2.07, -3.0, 2.55, 0.0, 0.01, 0.0};
    const std::vector<std::string> joints = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
    for (std::size_t i = 0; i < joints.size(); ++i) preset.locked_joints[o + joints[i]] = tucked[i];
    // Ready: Rethink's untucked pose, the gripper pointing down in front of the robot.
    preset.ready = right ? std::vector<double>{0.08, -1.0, 1.19, 1.94, -0.67, 1.03, 0.50}
                         : std::vector<double>{-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50};
    return preset;
  }
  return std::nullopt;
}

RobotModel RobotModel::from_urdf(const std::string& urdf_xml, const RobotLoadOptions& options) {
  // A xacro file is a macro source, not a URDF: its unexpanded ${...} and $(find ...) would
  // otherwise surface as misleading mesh or geometry errors.
  if (urdf_xml.find("xmlns:xacro") != std::string::npos || urdf_xml.find("<xacro:") != std::string::npos)
    throw InputError(options.source, "",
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
  ChainSpec chain;
  if (options.chain) {
    if (!options.group.empty())
      throw InputError(options.spec_source, group_field, "give either a chain or an SRDF group, not both");
    chain = *options.chain;
  } else if (options.srdf) {
    chain = detail::srdf_group_chain(*options.srdf, *urdf, options.group, options.spec_source, group_field, model.group_);
  } else if (preset) {
    chain = preset->chain;
  } else {
    throw InputError(options.spec_source, spec_field(options, "chain"),
                     "the robot '" + model.name_ + "' in " + options.source +
                         " has no built-in arm chain; name its base and tip links");
  }
  const auto base_link = urdf->getLink(chain.base);
  if (!base_link)
    throw InputError(options.spec_source, spec_field(options, "chain.base"),
                     "no link named '" + chain.base + "' in " + options.source);
  const auto tip_link = urdf->getLink(chain.tip);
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

  std::map<std::string, std::size_t> chain_index;  // link -> frame index
  std::set<std::string> chain_joints;
  for (std::size_t i = 0; i < path.size(); ++i) {
    chain_index[path[i]->name] = i;
    ChainFrame frame;
    frame.link = path[i]->name;
    if (i > 0) {
      const auto& joint = *path[i]->parent_joint;
      if (joint.mimic)
        throw InputError(options.source, "joint '" + joint.name + "'", "mimic joints inside the arm chain are not supported");
      frame.joint_name = joint.name;
      frame.origin = to_pose(joint.parent_to_joint_origin_transform);
      frame.group = model.frames_.back().group;
      if (movable(joint)) {
        chain_joints.insert(joint.name);
        ChainJoint info;
        info.name = joint.name;
        info.type = joint.type == urdf::Joint::PRISMATIC   ? JointType::kPrismatic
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
        frame.joint = static_cast<int>(model.joints_.size());
        frame.axis = unit_axis(joint);
        frame.group += 1;
        model.joints_.push_back(info);
      }
    }
    model.frames_.push_back(frame);
    model.coordinate_axis_.push_back(static_cast<signed char>(coordinate_axis(frame.axis)));
    model.origin_turns_.push_back(frame.origin.linear() == Eigen::Matrix3d::Identity() ? 0 : 1);
    model.origin_moves_.push_back(frame.origin.translation() == Eigen::Vector3d::Zero() ? 0 : 1);
  }
  if (model.joints_.empty())
    throw InputError(options.spec_source, spec_field(options, "chain"),
                     "the chain " + chain.base + " -> " + chain.tip + " has no movable joint");

  // Locked values for every movable joint off the chain: explicit, else preset, else 0 within limits.
  for (const auto& [name, value] : options.locked_joints) {
    const auto joint = urdf->getJoint(name);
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
  std::function<double(const urdf::Joint&, int)> locked_value = [&](const urdf::Joint& joint, int depth) -> double {
    if (joint.mimic) {
      const auto master = urdf->getJoint(joint.mimic->joint_name);
      if (!master || depth > 16 || chain_joints.count(master->name) || !movable(*master))
        throw InputError(options.source, "joint '" + joint.name + "' mimic",
                         "mimics '" + joint.mimic->joint_name + "', which is missing, fixed, on the chain or cyclic");
      return joint.mimic->multiplier * locked_value(*master, depth + 1) + joint.mimic->offset;
    }
    if (const auto it = options.locked_joints.find(joint.name); it != options.locked_joints.end()) return it->second;
    if (preset)
      if (const auto it = preset->locked_joints.find(joint.name); it != preset->locked_joints.end()) return it->second;
    if (joint.type == urdf::Joint::CONTINUOUS) return 0.0;
    return std::clamp(0.0, joint.limits->lower, joint.limits->upper);
  };

  // Place every link: static links get a world pose, links below a moving chain frame get an
  // offset from that frame.
  struct Placement {
    int frame;
    Pose offset;
  };
  std::map<std::string, Placement> placement;
  // Depth first with an explicit stack: a URDF's tree may be arbitrarily deep.
  std::vector<std::pair<const urdf::Link*, Placement>> pending{{urdf->getRoot().get(), {-1, options.base_pose}}};
  while (!pending.empty()) {
    const auto [link, here] = pending.back();
    pending.pop_back();
    placement[link->name] = here;
    for (const auto& joint : link->child_joints) {
      const auto child = urdf->getLink(joint->child_link_name);
      if (!child) continue;
      const auto it = chain_index.find(child->name);
      if (it != chain_index.end() && it->second > 0) {  // the chain continues through this joint
        pending.push_back({child.get(), {static_cast<int>(it->second), Pose::Identity()}});
        continue;
      }
      const double value = movable(*joint) ? locked_value(*joint, 0) : 0.0;
      if (movable(*joint)) model.locked_[joint->name] = value;
      pending.push_back({child.get(), {here.frame, here.offset * joint_transform(*joint, value)}});
    }
  }
  // Frame 0 is static; everything placed relative to it stays in world coordinates.
  model.chain_base_pose_ = placement.at(chain.base).offset;

  for (const auto& [link_name, where] : placement) {
    const auto link = urdf->getLink(link_name);
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& collision = *link->collision_array[k];
      LinkCollision element;
      element.link = link_name;
      element.label = link_name + "[" + std::to_string(k) + "]";
      element.shape = to_shape(*collision.geometry, options, "link '" + link_name + "' collision " + std::to_string(k));
      element.frame = where.frame;
      element.offset = where.offset * to_pose(collision.origin);
      element.group = where.frame < 0 ? 0 : model.frames_[static_cast<std::size_t>(where.frame)].group;
      model.collisions_.push_back(std::move(element));
    }
  }

  // Landmark frames: named links of the chain, else the links moved by joints 2, ceil(n/2) and n-1.
  const std::size_t n = model.joints_.size();
  auto frame_of_joint = [&](std::size_t joint) {
    for (std::size_t i = 0; i < model.frames_.size(); ++i)
      if (model.frames_[i].joint == static_cast<int>(joint)) return i;
    return std::size_t{0};
  };
  auto landmark = [&](const std::string& link, std::size_t fallback_joint, const char* which) {
    if (link.empty()) return frame_of_joint(std::min(fallback_joint, n - 1));
    const auto it = chain_index.find(link);
    if (it == chain_index.end())
      throw InputError(options.spec_source, spec_field(options, std::string("landmarks.") + which),
                       "link '" + link + "' is not on the chain " + chain.base + " -> " + chain.tip);
    return it->second;
  };
  model.shoulder_ = landmark(options.landmarks.shoulder, n >= 2 ? 1 : 0, "shoulder");
  model.elbow_ = landmark(options.landmarks.elbow, (n - 1) / 2, "elbow");
  model.wrist_ = landmark(options.landmarks.wrist, n >= 2 ? n - 2 : 0, "wrist");
  if (options.srdf) model.named_states_ = detail::srdf_named_states(*options.srdf, model);
  model.default_start_ = model.middle_configuration();
  const bool preset_chain =
      preset && (!options.chain || (options.chain->base == preset->chain.base && options.chain->tip == preset->chain.tip));
  if (preset_chain && preset->ready.size() == n) {
    model.default_start_ = Eigen::Map<const Eigen::VectorXd>(preset->ready.data(), static_cast<Eigen::Index>(n));
  }
  return model;
}

RobotModel RobotModel::load(const RobotSpec& spec, const std::string& scene_source,
                            const std::vector<std::filesystem::path>& package_paths, const std::string& chain_field,
                            const std::string& group_field) {
  RobotLoadOptions options;
  options.arm = spec.arm;
  options.chain = spec.chain;
  options.landmarks = spec.landmarks;
  options.locked_joints = spec.locked_joints;
  options.base_pose = spec.base_pose;
  options.package_paths = package_paths;
  options.spec_source = scene_source;
  options.spec_field = "robot";
  options.chain_field = chain_field;
  options.group = spec.group;
  options.group_field = group_field;
  std::string xml;
  if (spec.urdf_path.empty()) {
    const auto text = embedded_resource("robots/" + spec.model + ".urdf");
    if (!text)
      throw InputError(scene_source, "robot.model",
                       "unknown built-in robot '" + spec.model + "' (expected pr2, baxter or panda)");
    xml = std::string(*text);
    options.source = "<built-in " + spec.model + ">";
    if (const auto srdf = embedded_resource("robots/" + spec.model + ".srdf"); srdf && spec.srdf_path.empty())
      options.srdf = parse_srdf(std::string(*srdf), "<built-in " + spec.model + " srdf>");
  } else {
    std::ifstream in(spec.urdf_path, std::ios::binary);
    if (!in) throw InputError(spec.urdf_path, "", "cannot open URDF file for reading");
    std::stringstream buffer;
    buffer << in.rdbuf();
    xml = buffer.str();
    options.source = spec.urdf_path;
    options.urdf_directory = std::filesystem::path(spec.urdf_path).parent_path();
  }
  if (!spec.srdf_path.empty()) options.srdf = read_srdf_file(spec.srdf_path);
  return from_urdf(xml, options);
}

RobotModel RobotModel::load(const std::string& model, const std::string& arm, const std::optional<ChainSpec>& chain,
                            const std::vector<std::filesystem::path>& package_paths, const std::string& srdf,
                            const std::string& group) {
  RobotSpec spec;
  spec.model = model;
  spec.arm = arm;
  spec.chain = chain;
  spec.group = group;
  if (!is_builtin_robot(model)) {
    if (const std::string problem = file_problem(model); !problem.empty())
      throw InputError("", "--robot", "expected pr2, baxter, panda or the path of a URDF file; '" + model + "' " + problem);
    spec.urdf_path = std::filesystem::absolute(model).lexically_normal().string();
  }
  if (!srdf.empty()) {
    if (const std::string problem = file_problem(srdf); !problem.empty())
      throw InputError("", "--srdf", "expected the path of an SRDF file; '" + srdf + "' " + problem);
    spec.srdf_path = std::filesystem::absolute(srdf).lexically_normal().string();
  }
  return load(spec, "", package_paths, "--chain", "--group");
}

std::optional<Eigen::VectorXd> RobotModel::named_state(const std::string& name) const {
  for (const auto& [state, q] : named_states_)
    if (state == name) return q;
  return std::nullopt;
}

std::vector<std::string> RobotModel::joint_names() const {
  std::vector<std::string> names;
  for (const auto& joint : joints_) names.push_back(joint.name);
  return names;
}

std::optional<std::size_t> RobotModel::frame_index(const std::string& link) const {
  for (std::size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].link == link) return i;
  return std::nullopt;
}

namespace {

// L <- L R(axis, angle) for the pose's rotation L, R the rotation about the unit `axis`. About
// a coordinate axis e_k (k = `coordinate`, the usual case in URDF) two columns turn in their
// plane; any other axis (k = -1) uses Rodrigues' formula L R = c L + s L [a]x + (1 - c) (L a) a^T.
void rotate_about(Pose& pose, const Eigen::Vector3d& axis, int coordinate, double angle) {
  auto linear = pose.linear();
  const double s = std::sin(angle), c = std::cos(angle);
  if (coordinate >= 0) {
    // Columns k+1 and k+2 (cyclic) turn in their plane, the sense given by the axis' sign.
    const int u = (coordinate + 1) % 3, v = (coordinate + 2) % 3;
    const double sk = axis[coordinate] * s;
    const Eigen::Vector3d cu = linear.col(u), cv = linear.col(v);
    linear.col(u) = c * cu + sk * cv;
    linear.col(v) = c * cv - sk * cu;
    return;
  }
  const Eigen::Vector3d la = linear * axis;
  Eigen::Matrix3d cross;
  cross << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  linear = c * linear + s * (linear * cross) + (1 - c) * la * axis.transpose();
}

}  // namespace

void RobotModel::forward_kinematics(const Eigen::VectorXd& q, std::vector<Pose>& frames) const {
  frames.resize(frames_.size());
  frames[0] = chain_base_pose_;
  for (std::size_t i = 1; i < frames_.size(); ++i) {
    const ChainFrame& frame = frames_[i];
    const Pose& parent = frames[i - 1];
    Pose& pose = frames[i];
    // Products with an identity rotation or a zero translation (most URDF origins have one)
    // are skipped; the results are the same values (an exact zero may keep its sign).
    if (origin_moves_[i])
      pose.translation() = parent.linear() * frame.origin.translation() + parent.translation();
    else
      pose.translation() = parent.translation();
    if (origin_turns_[i])
      pose.linear() = parent.linear() * frame.origin.linear();
    else
      pose.linear() = parent.linear();
    if (frame.joint >= 0) {
      const double value = q[frame.joint];
      if (joints_[static_cast<std::size_t>(frame.joint)].type == JointType::kPrismatic)
        pose.translation() += pose.linear() * (value * frame.axis);
      else
        rotate_about(pose, frame.axis, coordinate_axis_[i], value);
    }
  }
}

std::vector<Pose> RobotModel::forward_kinematics(const Eigen::VectorXd& q) const {
  std::vector<Pose> frames;
  forward_kinematics(q, frames);
  return frames;
}

Pose RobotModel::tool_pose(const Eigen::VectorXd& q) const {
  std::vector<Pose> frames;
  forward_kinematics(q, frames);
  return frames.back();
}

bool RobotModel::within_limits(const Eigen::VectorXd& q, double tolerance) const {
  if (static_cast<std::size_t>(q.size()) != joints_.size()) return false;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (!std::isfinite(q[static_cast<Eigen::Index>(i)])) return false;
    if (joints_[i].continuous()) continue;
    if (q[static_cast<Eigen::Index>(i)] < joints_[i].lower - tolerance ||
        q[static_cast<Eigen::Index>(i)] > joints_[i].upper + tolerance)
      return false;
  }
  return true;
}

Eigen::VectorXd RobotModel::wrap(const Eigen::VectorXd& q) const {
  Eigen::VectorXd out = q;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (!joints_[i].continuous()) continue;
    double& v = out[static_cast<Eigen::Index>(i)];
    v = std::remainder(v, 2 * kPi);
    if (v >= kPi) v -= 2 * kPi;
  }
  return out;
}

Eigen::VectorXd RobotModel::random_configuration(Rng& rng) const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(joints_.size()));
  for (std::size_t i = 0; i < joints_.size(); ++i)
    q[static_cast<Eigen::Index>(i)] = uniform(rng, joints_[i].lower, joints_[i].upper);
  return q;
}

Eigen::VectorXd RobotModel::middle_configuration() const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(joints_.size()));
  for (std::size_t i = 0; i < joints_.size(); ++i)
    q[static_cast<Eigen::Index>(i)] = joints_[i].continuous() ? 0.0 : 0.5 * (joints_[i].lower + joints_[i].upper);
  return q;
}

Eigen::VectorXd RobotModel::checked_configuration(const std::vector<double>& values, const std::string& source,
                                                  const std::string& field) const {
  if (values.size() != joints_.size()) {
    std::string names;
    for (const auto& joint : joints_) names += (names.empty() ? "" : ", ") + joint.name;
    throw InputError(source, field,
                     "expected " + std::to_string(joints_.size()) + " joint values (" + names + "), got " +
                         std::to_string(values.size()));
  }
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const ChainJoint& joint = joints_[i];
    const std::string entry = field + "[" + std::to_string(i) + "]";
    if (!std::isfinite(values[i])) throw InputError(source, entry, "joint value is not finite");
    if (!joint.continuous() && (values[i] < joint.lower - 1e-9 || values[i] > joint.upper + 1e-9))
      throw InputError(source, entry,
                       "value " + number_text(values[i]) + " of joint '" + joint.name + "' is outside its limits [" +
                           number_text(joint.lower) + ", " + number_text(joint.upper) + "]");
    q[static_cast<Eigen::Index>(i)] = values[i];
  }
  return wrap(q);
}

}  // namespace coactive
