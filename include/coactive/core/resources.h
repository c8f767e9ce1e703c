#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coactive {

/// A file compiled into the library (built-in robot models and scenes), by its path in the
/// source tree, e.g. "robots/pr2.urdf". Empty when there is no such resource.
std::optional<std::string_view> embedded_resource(const std::string& key);

/// Keys of all embedded resources, sorted.
std::vector<std::string> embedded_resource_keys();

}  // namespace coactive
