// Joint limits beyond the URDF (joint_limits.h): MoveIt's joint_limits.yaml read with yaml-cpp,
// then the scene's own per-joint values.
#include "joint_limits.h"

#include <cmath>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "coactive/core/error.h"

namespace coactive::detail {
namespace {

ChainJoint* chain_joint(std::vector<ChainJoint>& joints, const std::string& name) {
  for (ChainJoint& joint : joints)
    if (joint.name == name) return &joint;
  return nullptr;
}

/// One limit of a joint's entry: absent, switched off by its has_ flag, or a positive number.
std::optional<double> yaml_limit(const YAML::Node& entry, const std::string& joint, const char* has, const char* key,
                                 const std::string& source) {
  const std::string field = "joint_limits." + joint + "." + key;
  try {
    if (entry[has] && !entry[has].as<bool>()) return std::nullopt;
    if (!entry[key]) return std::nullopt;
    const double value = entry[key].as<double>();
    if (!(value > 0.0) || !std::isfinite(value)) throw InputError(source, field, "expected a positive number");
    return value;
  } catch (const YAML::Exception&) {
    throw InputError(source, field, std::string("expected ") + (entry[has] ? "true or false and " : "") + "a number");
  }
}

}  // namespace

void apply_joint_limits(std::vector<ChainJoint>& joints, const RobotLoadOptions& options) {
  if (options.joint_limits_yaml) {
    const std::string& source = options.joint_limits_source;
    YAML::Node root;
    try {
      root = YAML::Load(*options.joint_limits_yaml);
    } catch (const YAML::Exception& e) {
      throw InputError(source, "", std::string("not valid YAML: ") + e.what());
    }
    const YAML::Node limits = root.IsMap() ? root["joint_limits"] : YAML::Node();
    if (!limits || !limits.IsMap())
      throw InputError(source, "joint_limits", "expected a map of joints, as in MoveIt's joint_limits.yaml");
    for (const auto& item : limits) {
      const std::string name = item.first.as<std::string>();
      ChainJoint* joint = chain_joint(joints, name);
      if (!joint) continue;  // the fingers, the other arm, ...
      if (!item.second.IsMap()) throw InputError(source, "joint_limits." + name, "expected a map of limits");
      if (const auto v = yaml_limit(item.second, name, "has_velocity_limits", "max_velocity", source)) joint->velocity = *v;
      if (const auto a = yaml_limit(item.second, name, "has_acceleration_limits", "max_acceleration", source))
        joint->acceleration = *a;
    }
  }
  for (const auto& [name, limit] : options.joint_limits) {
    ChainJoint* joint = chain_joint(joints, name);
    if (!joint) {
      std::string names;
      for (const ChainJoint& j : joints) names += (names.empty() ? "" : ", ") + j.name;
      const std::string field =
          options.spec_field.empty() ? "joint_limits." + name : options.spec_field + ".joint_limits." + name;
      throw InputError(options.spec_source, field, "'" + name + "' is not a joint of the chain (" + names + ")");
    }
    if (limit.max_velocity) joint->velocity = *limit.max_velocity;
    if (limit.max_acceleration) joint->acceleration = *limit.max_acceleration;
  }
}

}  // namespace coactive::detail
