// Where a URDF's mesh URIs point: the one resolver of the robot loader and the server.
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "coactive/robot/robot_model.h"

namespace coactive {

std::vector<std::filesystem::path> mesh_uri_candidates(const std::string& uri,
                                                       const std::vector<std::filesystem::path>& package_paths,
                                                       const std::filesystem::path& urdf_directory) {
  std::vector<std::filesystem::path> candidates;
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest = uri.substr(10);
    const auto slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const std::string inner = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::vector<std::filesystem::path> roots = package_paths;
    if (!urdf_directory.empty()) {
      roots.push_back(urdf_directory);
      roots.push_back(urdf_directory.parent_path());
    }
    for (const auto& root : roots) {
      candidates.push_back(root / package / inner);
      candidates.push_back(root / inner);
    }
  } else {
    std::filesystem::path path(uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri);
    if (path.is_relative()) path = urdf_directory / path;
    candidates.push_back(path);
  }
  return candidates;
}

std::optional<std::filesystem::path> resolve_mesh_uri(const std::string& uri,
                                                      const std::vector<std::filesystem::path>& package_paths,
                                                      const std::filesystem::path& urdf_directory) {
  std::error_code error;
  for (const auto& candidate : mesh_uri_candidates(uri, package_paths, urdf_directory))
    if (std::filesystem::is_regular_file(candidate, error)) return std::filesystem::absolute(candidate).lexically_normal();
  return std::nullopt;
}

}  // namespace coactive
