#include "srdf_groups.h"

#include <algorithm>
#include <map>
#include <set>

#include "coactive/core/error.h"

namespace coactive::detail {
namespace {

bool movable(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

/// A group naming what the URDF does not have (a link, a joint, a chain whose tip is not below
/// its base), or containing itself: bad input whether or not the group is the one used.
struct BadGroup {
  std::string reason;
};

std::size_t depth(const urdf::ModelInterface& urdf, const std::string& link) {
  std::size_t d = 0;
  for (auto l = urdf.getLink(link); l && l->getParent(); l = l->getParent()) ++d;
  return d;
}

/// Every URDF joint a group names, through its chains, joints, links and subgroups (each
/// subgroup's joints found once, in `done`, however often groups name it).
/// @throws BadGroup for names the URDF lacks and a group containing itself
std::set<std::string> group_joints(const SemanticRobotDescription& srdf, const urdf::ModelInterface& urdf,
                                   const SrdfGroup& group, std::set<std::string>& visiting,
                                   std::map<std::string, std::set<std::string>>& done) {
  if (const auto found = done.find(group.name); found != done.end()) return found->second;
  if (!visiting.insert(group.name).second) throw BadGroup{"it contains itself through its subgroups"};
  std::set<std::string> joints;
  for (const auto& [base, tip] : group.chains) {
    if (!urdf.getLink(base)) throw BadGroup{"its chain names link '" + base + "', which the URDF does not have"};
    auto link = urdf.getLink(tip);
    if (!link) throw BadGroup{"its chain names link '" + tip + "', which the URDF does not have"};
    // Up from the tip to the base; past the root (no parent joint) the tip was not below it.
    for (; link->name != base && link->parent_joint; link = link->getParent()) joints.insert(link->parent_joint->name);
    if (link->name != base) throw BadGroup{"its chain's link '" + tip + "' is not below link '" + base + "'"};
  }
  for (const std::string& joint : group.joints) {
    if (!urdf.getJoint(joint)) throw BadGroup{"it names joint '" + joint + "', which the URDF does not have"};
    joints.insert(joint);
  }
  for (const std::string& name : group.links) {
    const auto link = urdf.getLink(name);
    if (!link) throw BadGroup{"it names link '" + name + "', which the URDF does not have"};
    if (link->parent_joint) joints.insert(link->parent_joint->name);
  }
  for (const std::string& sub : group.subgroups) {
    const auto inner = group_joints(srdf, urdf, *srdf.find_group(sub), visiting, done);
    joints.insert(inner.begin(), inner.end());
  }
  visiting.erase(group.name);
  done[group.name] = joints;
  return joints;
}

/// The group as one serial chain: from the parent link of its topmost joint to the child link
/// of its deepest, every joint of the group on that path and every movable joint on the path in
/// the group.
/// @throws std::string (the reason) when it is not one
ChainSpec serial_chain(const SemanticRobotDescription& srdf, const urdf::ModelInterface& urdf, const SrdfGroup& group) {
  std::set<std::string> visiting;
  std::map<std::string, std::set<std::string>> done;
  const std::set<std::string> joints = group_joints(srdf, urdf, group, visiting, done);
  if (group.chains.size() == 1 && group.joints.empty() && group.links.empty() && group.subgroups.empty())
    return ChainSpec{group.chains[0].first, group.chains[0].second};
  if (joints.empty()) throw std::string("it has no joints");
  std::string deepest;
  std::size_t deepest_depth = 0;
  for (const std::string& joint : joints) {
    const std::size_t d = depth(urdf, urdf.getJoint(joint)->child_link_name);
    if (deepest.empty() || d > deepest_depth) deepest = joint, deepest_depth = d;
  }
  std::set<std::string> above;  // joints from the deepest one up to the root
  for (auto link = urdf.getLink(urdf.getJoint(deepest)->child_link_name); link && link->parent_joint;
       link = link->getParent())
    above.insert(link->parent_joint->name);
  for (const std::string& joint : joints)
    if (!above.count(joint)) throw "joints '" + joint + "' and '" + deepest + "' are on different branches of the URDF";
  std::size_t found = 0;
  std::string base;
  for (auto link = urdf.getLink(urdf.getJoint(deepest)->child_link_name); found < joints.size(); link = link->getParent()) {
    const std::string& joint = link->parent_joint->name;
    const bool in_group = joints.count(joint) > 0;
    if (!in_group && movable(*link->parent_joint))
      throw "movable joint '" + joint + "' lies between its joints but is not in the group";
    if (in_group) ++found;
    base = link->parent_joint->parent_link_name;
  }
  return ChainSpec{base, urdf.getJoint(deepest)->child_link_name};
}

std::size_t movable_joints(const urdf::ModelInterface& urdf, const ChainSpec& chain) {
  std::size_t count = 0;
  for (auto link = urdf.getLink(chain.tip); link && link->name != chain.base; link = link->getParent())
    if (link->parent_joint && movable(*link->parent_joint)) ++count;
  return count;
}

}  // namespace

ChainSpec srdf_group_chain(const SemanticRobotDescription& srdf, const urdf::ModelInterface& urdf,
                           const std::string& requested, const std::string& spec_source, const std::string& field,
                           std::string& group_name) {
  if (!requested.empty()) {
    const SrdfGroup* group = srdf.find_group(requested);
    if (!group) {
      std::string names;
      for (const SrdfGroup& g : srdf.groups) names += (names.empty() ? "" : ", ") + g.name;
      throw InputError(spec_source, field,
                       "the SRDF " + srdf.source + " has no group '" + requested + "' (it has: " +
                           (names.empty() ? std::string("none") : names) + ")");
    }
    try {
      group_name = requested;
      return serial_chain(srdf, urdf, *group);
    } catch (const std::string& reason) {
      throw InputError(spec_source, field,
                       "group '" + requested + "' of " + srdf.source + " is not one serial chain of the URDF: " + reason);
    } catch (const BadGroup& bad) {
      throw InputError(spec_source, field, "group '" + requested + "' of " + srdf.source + ": " + bad.reason);
    }
  }
  std::vector<std::pair<std::string, ChainSpec>> arms;
  for (std::size_t g = 0; g < srdf.groups.size(); ++g) {
    const SrdfGroup& group = srdf.groups[g];
    try {
      const ChainSpec chain = serial_chain(srdf, urdf, group);
      if (movable_joints(urdf, chain) >= 2) arms.emplace_back(group.name, chain);
    } catch (const std::string&) {
      // Not a serial chain (a hand, a whole robot): not a candidate for the arm.
    } catch (const BadGroup& bad) {
      throw InputError(srdf.source, "group[" + std::to_string(g) + "] '" + group.name + "'", bad.reason);
    }
  }
  if (arms.size() == 1) {
    group_name = arms[0].first;
    return arms[0].second;
  }
  std::string names;
  for (const auto& [name, chain] : arms) names += (names.empty() ? "" : ", ") + name;
  throw InputError(spec_source, field,
                   arms.empty() ? "no group of the SRDF " + srdf.source +
                                      " is a serial chain with two or more movable joints; name the chain"
                                : "the SRDF " + srdf.source + " has several arm groups (" + names + "); name one");
}

std::vector<std::pair<std::string, std::string>> srdf_disabled_pairs(const SemanticRobotDescription& srdf,
                                                                     const urdf::ModelInterface& urdf,
                                                                     const std::string& urdf_source) {
  if (srdf.robot != urdf.getName())
    throw InputError(srdf.source, "robot",
                     "describes the robot '" + srdf.robot + "', but the URDF " + urdf_source + " is of '" +
                         urdf.getName() + "'");
  std::set<std::pair<std::string, std::string>> pairs;
  auto ordered = [](const std::string& a, const std::string& b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); };
  auto check = [&](const std::string& link, const std::string& where) {
    if (!urdf.getLink(link))
      throw InputError(srdf.source, where, "names link '" + link + "', which the URDF '" + urdf.getName() + "' does not have");
  };
  for (std::size_t i = 0; i < srdf.disabled_collisions.size(); ++i) {
    const auto& [a, b] = srdf.disabled_collisions[i];
    const std::string where = "disable_collisions[" + std::to_string(i) + "]";
    check(a, where);
    check(b, where);
    pairs.insert(ordered(a, b));
  }
  std::set<std::pair<std::string, std::string>> enabled;
  for (std::size_t i = 0; i < srdf.enabled_collisions.size(); ++i) {
    const auto& [a, b] = srdf.enabled_collisions[i];
    const std::string where = "enable_collisions[" + std::to_string(i) + "]";
    check(a, where);
    check(b, where);
    enabled.insert(ordered(a, b));
  }
  for (std::size_t i = 0; i < srdf.disabled_links.size(); ++i) {
    const std::string& link = srdf.disabled_links[i];
    check(link, "disable_default_collisions[" + std::to_string(i) + "]");
    for (const auto& [other, unused] : urdf.links_)
      if (other != link && !enabled.count(ordered(link, other))) pairs.insert(ordered(link, other));
  }
  return {pairs.begin(), pairs.end()};
}

std::vector<std::pair<std::string, Eigen::VectorXd>> srdf_named_states(const SemanticRobotDescription& srdf,
                                                                       const RobotModel& model) {
  std::vector<std::pair<std::string, Eigen::VectorXd>> states;
  for (std::size_t s = 0; s < srdf.group_states.size(); ++s) {
    const SrdfGroupState& state = srdf.group_states[s];
    std::vector<double> values;
    for (const ChainJoint& joint : model.joints()) {
      const auto it = std::find_if(state.values.begin(), state.values.end(),
                                   [&](const auto& value) { return value.first == joint.name; });
      if (it == state.values.end()) break;
      values.push_back(it->second);
    }
    if (values.size() != model.dof()) continue;
    bool known = false;
    for (const auto& [name, unused] : states) known = known || name == state.name;
    if (known) continue;  // the same name in another group: the first covering the chain wins
    states.emplace_back(state.name, model.checked_configuration(values, srdf.source,
                                                                "group_state[" + std::to_string(s) + "] '" + state.name + "'"));
  }
  return states;
}

}  // namespace coactive::detail
