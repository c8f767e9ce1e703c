// Reading MoveIt's Semantic Robot Description Format (SRDF) with tinyxml2. Only the document's
// content is checked here; whether its groups, links and joints exist in a URDF is checked where
// the robot is loaded (robot_model.cpp).

#include "coactive/robot/srdf.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include <tinyxml2.h>

#include "coactive/core/error.h"
#include "coactive/core/files.h"

namespace coactive {
namespace {

/// "group[2] 'panda_arm'" style names of elements for messages.
std::string element_name(const char* tag, std::size_t index, const char* name = nullptr) {
  std::string text = std::string(tag) + "[" + std::to_string(index) + "]";
  if (name && *name) text += " '" + std::string(name) + "'";
  return text;
}

std::string required(const tinyxml2::XMLElement& element, const char* attribute, const std::string& source,
                     const std::string& where) {
  const char* value = element.Attribute(attribute);
  if (!value || !*value) throw InputError(source, where, std::string("has no '") + attribute + "' attribute");
  return value;
}

double number(const std::string& text, const std::string& source, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value))
    throw InputError(source, where, "expected a finite number, got '" + text + "'");
  return value;
}

SrdfGroup read_group(const tinyxml2::XMLElement& element, std::size_t index, const std::string& source) {
  SrdfGroup group;
  group.name = required(element, "name", source, element_name("group", index));
  const std::string where = element_name("group", index, group.name.c_str());
  for (const tinyxml2::XMLElement* child = element.FirstChildElement(); child; child = child->NextSiblingElement()) {
    const std::string tag = child->Name();
    if (tag == "chain") {
      group.chains.emplace_back(required(*child, "base_link", source, where + ".chain"),
                                required(*child, "tip_link", source, where + ".chain"));
    } else if (tag == "joint") {
      group.joints.push_back(required(*child, "name", source, where + ".joint"));
    } else if (tag == "link") {
      group.links.push_back(required(*child, "name", source, where + ".link"));
    } else if (tag == "group") {
      group.subgroups.push_back(required(*child, "name", source, where + ".group"));
    } else {
      throw InputError(source, where, "unexpected element <" + tag + "> (expected chain, joint, link or group)");
    }
  }
  return group;
}

SrdfGroupState read_state(const tinyxml2::XMLElement& element, std::size_t index, const std::string& source) {
  SrdfGroupState state;
  state.name = required(element, "name", source, element_name("group_state", index));
  const std::string where = element_name("group_state", index, state.name.c_str());
  state.group = required(element, "group", source, where);
  std::set<std::string> seen;
  for (const tinyxml2::XMLElement* joint = element.FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = required(*joint, "name", source, where + ".joint");
    const std::string field = where + ".joint '" + name + "'";
    if (!seen.insert(name).second) throw InputError(source, field, "is given twice");
    // A multi-DOF joint's value is a list; the joints coactive moves have one value each.
    const std::string value = required(*joint, "value", source, field);
    state.values.emplace_back(name, number(value, source, field + ".value"));
  }
  return state;
}

}  // namespace

const SrdfGroup* SemanticRobotDescription::find_group(const std::string& name) const {
  for (const SrdfGroup& group : groups)
    if (group.name == name) return &group;
  return nullptr;
}

SemanticRobotDescription parse_srdf(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument document;
  if (document.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw InputError(source, "", std::string("not a valid SRDF: ") + document.ErrorStr());
  const tinyxml2::XMLElement* root = document.RootElement();
  if (!root || std::string(root->Name()) != "robot")
    throw InputError(source, "", "not an SRDF: the root element must be <robot>");
  SemanticRobotDescription srdf;
  srdf.source = source;
  srdf.robot = required(*root, "name", source, "robot");

  std::size_t groups = 0, states = 0, pairs = 0, enabled = 0, links = 0;
  std::set<std::string> group_names;
  std::set<std::pair<std::string, std::string>> state_names;
  for (const tinyxml2::XMLElement* element = root->FirstChildElement(); element;
       element = element->NextSiblingElement()) {
    const std::string tag = element->Name();
    if (tag == "group") {
      SrdfGroup group = read_group(*element, groups++, source);
      if (!group_names.insert(group.name).second)
        throw InputError(source, element_name("group", groups - 1, group.name.c_str()), "a group of that name is defined earlier");
      srdf.groups.push_back(std::move(group));
    } else if (tag == "group_state") {
      SrdfGroupState state = read_state(*element, states++, source);
      if (!state_names.insert({state.group, state.name}).second)
        throw InputError(source, element_name("group_state", states - 1, state.name.c_str()),
                         "group '" + state.group + "' has an earlier state of that name");
      srdf.group_states.push_back(std::move(state));
    } else if (tag == "disable_collisions" || tag == "enable_collisions") {
      const bool disable = tag == "disable_collisions";
      const std::string where = element_name(tag.c_str(), disable ? pairs++ : enabled++);
      auto pair = std::make_pair(required(*element, "link1", source, where), required(*element, "link2", source, where));
      (disable ? srdf.disabled_collisions : srdf.enabled_collisions).push_back(std::move(pair));
    } else if (tag == "disable_default_collisions") {
      srdf.disabled_links.push_back(required(*element, "link", source, element_name(tag.c_str(), links++)));
    }
    // virtual_joint, end_effector, passive_joint, link_sphere_approximation: read past.
  }
  // Subgroups must name groups of the document, without cycles.
  for (std::size_t i = 0; i < srdf.groups.size(); ++i)
    for (const std::string& sub : srdf.groups[i].subgroups)
      if (!group_names.count(sub))
        throw InputError(source, element_name("group", i, srdf.groups[i].name.c_str()),
                         "names group '" + sub + "', which the SRDF does not define");
  for (std::size_t i = 0; i < srdf.group_states.size(); ++i)
    if (!group_names.count(srdf.group_states[i].group))
      throw InputError(source, element_name("group_state", i, srdf.group_states[i].name.c_str()),
                       "is a state of group '" + srdf.group_states[i].group + "', which the SRDF does not define");
  return srdf;
}

SemanticRobotDescription read_srdf_file(const std::string& path) {
  return parse_srdf(read_text_file(path, "", "an SRDF file"), path);
}

}  // namespace coactive
