#pragma once

// What an SRDF means for one URDF: which chain a planning group is, which link pairs it lets
// touch. Used by the robot loader only.

#include <string>
#include <utility>
#include <vector>

#include <urdf_model/model.h>

#include "coactive/core/scene.h"
#include "coactive/robot/robot_model.h"
#include "coactive/robot/srdf.h"

namespace coactive::detail {

/// The chain of the planning group `requested`, or, when it is empty, of the only group of
/// the SRDF that is a serial chain with at least two movable joints. `group_name` is set to
/// the group used.
/// @throws InputError naming `spec_source` and `field`: an unknown group, a group that is not
///         one serial chain of the URDF, no or several serial groups when none is named
ChainSpec srdf_group_chain(const SemanticRobotDescription& srdf, const urdf::ModelInterface& urdf,
                           const std::string& requested, const std::string& spec_source, const std::string& field,
                           std::string& group_name);

/// The link pairs the SRDF disables (`disable_collisions`, and `disable_default_collisions`
/// less its `enable_collisions`), each once as (a, b).
/// @throws InputError naming the SRDF element when it names a link the URDF does not have, or
///         the SRDF's `robot` when it describes a robot of another name than the URDF's
std::vector<std::pair<std::string, std::string>> srdf_disabled_pairs(const SemanticRobotDescription& srdf,
                                                                     const urdf::ModelInterface& urdf,
                                                                     const std::string& urdf_source);

/// The SRDF's group states that give every chain joint of `model` a value, in file order, as
/// chain configurations (a name given by several groups: the first that covers the chain).
/// @throws InputError naming the state when a value is outside its joint's limits
std::vector<std::pair<std::string, Eigen::VectorXd>> srdf_named_states(const SemanticRobotDescription& srdf,
                                                                       const RobotModel& model);

}  // namespace coactive::detail
