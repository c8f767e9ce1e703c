// The robot's files of a session: its URDF (GET .../robot.urdf), the files named relative to
// it (GET .../files/{path}) and its package:// meshes (GET .../meshes/{package}/{path}), each
// only when a URDF of the session names it.
#include "session_request.h"

namespace coactive {

using namespace server_detail;

ApiResponse Service::SessionRequest::robot_file(const std::string& what) {
  ApiResponse response;
  const std::size_t n = parts.size();
  if (n == 4 && what == "robot.urdf") {
    allow("GET");
    std::size_t t = s.current < s.tasks.size() ? s.current : 0;
    if (const auto it = query.find("task"); it != query.end()) t = task_index(it->second);
    const RobotSpec& robot = s.tasks[t]->scene.robot;
    if (robot.urdf_path.empty()) {
      const auto text = embedded_resource("robots/" + robot.model + ".urdf");
      if (!text) throw ApiError(404, "no URDF for robot " + robot.model);
      response.raw = std::string(*text);
    } else {
      // Mesh files named by a path relative to the URDF are served by the files route: the
      // served text names them files/<path>, which a browser resolves against this URL.
      response.raw = relative_meshes_to_files_route(read_file_bytes(robot.urdf_path));
    }
    response.content_type = "application/xml";
    return response;
  }
  if (n >= 5 && what == "files") {
    allow("GET");
    const std::string rest = joined_file_path(parts, 4);
    for (const auto& task : s.tasks) {
      const RobotSpec& robot = task->scene.robot;
      if (robot.urdf_path.empty()) continue;
      const std::string urdf = read_file_bytes(robot.urdf_path);
      if (urdf.find("filename=\"" + rest + "\"") == std::string::npos) continue;
      const auto path = std::filesystem::path(robot.urdf_path).parent_path() / rest;
      if (!std::filesystem::is_regular_file(path)) throw ApiError(404, rest + " is not found next to the URDF", "path");
      set_file_body(path, response.raw, response.content_type);
      return response;
    }
    throw ApiError(404, "the session's URDFs name no file " + rest, "path");
  }
  if (n >= 6 && what == "meshes") {
    allow("GET");
    const std::string rest = joined_file_path(parts, 5);
    const std::string uri = "package://" + parts[4] + "/" + rest;
    for (const auto& task : s.tasks) {
      const RobotSpec& robot = task->scene.robot;
      if (robot.urdf_path.empty()) continue;
      const std::string urdf = read_file_bytes(robot.urdf_path);
      if (urdf.find(uri) == std::string::npos) continue;
      // The robot loader's resolver: the same file the robot was loaded with.
      if (const auto path = resolve_mesh_uri(uri, service.options_.package_paths, std::filesystem::path(robot.urdf_path).parent_path())) {
        set_file_body(*path, response.raw, response.content_type);
        return response;
      }
      throw ApiError(404, uri + " is not found in the package paths", "path");
    }
    throw ApiError(404, "the session's URDFs name no mesh " + uri, "path");
  }
  throw ApiError(404, "no route " + what + " in a session");
}

}  // namespace coactive
