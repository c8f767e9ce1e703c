// The robot model (docs/robots.md): the presets of the built-in robots, loading a robot from a
// scene's description or the command line, and the kinematics of the arm chain. Reading a URDF
// into the model (RobotModel::from_urdf) is in urdf_model.cpp.
#include "coactive/robot/robot_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <system_error>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/core/resources.h"
#include "number_text.h"

namespace coactive {
namespace {

using detail::number_text;

constexpr double kPi = std::numbers::pi;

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
  // Joint limits: the scene's MoveIt joint_limits.yaml, else the built-in robot's own.
  if (!spec.joint_limits_path.empty()) {
    std::ifstream in(spec.joint_limits_path, std::ios::binary);
    if (!in) throw InputError(spec.joint_limits_path, "", "cannot open the joint limits file for reading");
    std::stringstream buffer;
    buffer << in.rdbuf();
    options.joint_limits_yaml = buffer.str();
    options.joint_limits_source = spec.joint_limits_path;
  } else if (spec.urdf_path.empty()) {
    if (const auto text = embedded_resource("robots/" + spec.model + ".joint_limits.yaml")) {
      options.joint_limits_yaml = std::string(*text);
      options.joint_limits_source = "<built-in " + spec.model + " joint limits>";
    }
  }
  options.joint_limits = spec.joint_limits;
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

Eigen::VectorXd nearest_turns(const Eigen::VectorXd& q, const Eigen::VectorXd& reference, const std::vector<bool>& continuous) {
  Eigen::VectorXd out = q;
  for (Eigen::Index j = 0; j < out.size() && static_cast<std::size_t>(j) < continuous.size(); ++j)
    if (continuous[static_cast<std::size_t>(j)]) out[j] += 2 * kPi * std::round((reference[j] - out[j]) / (2 * kPi));
  return out;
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
