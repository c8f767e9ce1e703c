#pragma once

#include <string>
#include <utility>
#include <vector>

namespace coactive {

/// A planning group of an SRDF: a set of joints given by chains, joints, links and other groups.
struct SrdfGroup {
  std::string name;
  std::vector<std::pair<std::string, std::string>> chains;  ///< (base_link, tip_link)
  std::vector<std::string> joints;
  std::vector<std::string> links;
  std::vector<std::string> subgroups;
};

/// A named configuration of a group (`<group_state>`): joint values in the order given.
struct SrdfGroupState {
  std::string name;
  std::string group;
  std::vector<std::pair<std::string, double>> values;
};

/// What coactive reads of a MoveIt Semantic Robot Description (SRDF): planning groups, group
/// states and the pairs of links whose collisions are disabled. Virtual joints, end effectors
/// and passive joints are read past (the arm chain, its collisions and start poses are what
/// coactive needs; docs/robots.md).
struct SemanticRobotDescription {
  std::string source;  ///< file name (or "<built-in panda>") for messages
  std::string robot;   ///< the `<robot name>`: must be the URDF's
  std::vector<SrdfGroup> groups;
  std::vector<SrdfGroupState> group_states;
  /// `<disable_collisions link1 link2>`, in file order.
  std::vector<std::pair<std::string, std::string>> disabled_collisions;
  /// `<disable_default_collisions link>`: links whose every collision is disabled unless an
  /// `<enable_collisions>` pair names them.
  std::vector<std::string> disabled_links;
  std::vector<std::pair<std::string, std::string>> enabled_collisions;

  const SrdfGroup* find_group(const std::string& name) const;
};

/// Parses an SRDF document.
/// @throws InputError naming `source` and the element: not XML, no `<robot>` root, a group,
///         state or pair without its names, a value that is not a number, two groups or two
///         states of one group with the same name
SemanticRobotDescription parse_srdf(const std::string& xml, const std::string& source);

/// Reads and parses an SRDF file.
/// @throws InputError naming the file
SemanticRobotDescription read_srdf_file(const std::string& path);

}  // namespace coactive
