// The routes of one task of a session: its document (GET .../tasks/{t}), ranking, the
// explanation of two candidates, its scene meshes and its trajectories; feedback goes to
// feedback_routes.cpp.
#include "session_request.h"

namespace coactive {

using namespace server_detail;

ApiResponse Service::SessionRequest::task_route(std::size_t t) {
  ApiResponse response;
  const std::size_t n = parts.size();
  TaskState& task = s.task(t);
  if (n == 5) {
    allow("GET");
    response.body = task_summary(t);
    response.body["session"] = id;
    response.body["scene_json"] = task.scene_json;
    response.body["joint_names"] = task.robot->joint_names();
    response.body["locked_joints"] = task.robot->locked_joints();
    response.body["base_pose"] = pose_to_json(task.robot->base_pose());
    response.body["model_version"] = s.model_updates;
    response.body["ranking"] = ranking_json(t);
    // Where a browser fetches the scene's mesh files: {object name: {"url", "format"}}.
    nlohmann::json meshes = nlohmann::json::object();
    auto add_mesh = [&](const std::string& name, const Shape& shape, const std::string& key) {
      if (const auto* mesh = std::get_if<Mesh>(&shape))
        meshes[name] = {{"url", "/api/sessions/" + id + "/tasks/" + std::to_string(t) + "/meshes/" + key},
                        {"format", mesh_format(mesh->resolved_path)}};
    };
    for (std::size_t i = 0; i < task.scene.objects.size(); ++i)
      add_mesh(task.scene.objects[i].name, task.scene.objects[i].shape, std::to_string(i));
    add_mesh(task.scene.manipulated.name, task.scene.manipulated.shape, kManipulatedKey);
    response.body["scene_meshes"] = meshes;
    if (query.count("trajectories") && query.at("trajectories") != "0")
      response.body["trajectories"] =
          trajectory_set_to_json(task.scene.name, *task.robot, task.trajectories, nlohmann::json::object())["trajectories"];
    return response;
  }
  const std::string& action = parts[5];
  if (n == 6 && action == "explain") {
    allow("GET");
    // Why the session's model ranks trajectory a above or below b (docs/learning.md).
    for (const char* key : {"a", "b"})
      if (!query.count(key)) throw ApiError(400, "name the two trajectories to compare: ?a=ID&b=ID", key);
    const Trajectory& a = task.trajectory(query.at("a"), "a");
    const Trajectory& b = task.trajectory(query.at("b"), "b");
    const Eigen::MatrixXd raw = s.raw_features(task, {a, b}, 1);
    const Eigen::VectorXd scaled_a = task.phi.row(static_cast<Eigen::Index>(task.index.at(a.id))).transpose();
    const Eigen::VectorXd scaled_b = task.phi.row(static_cast<Eigen::Index>(task.index.at(b.id))).transpose();
    const PreferenceExplanation why =
        explain_preference(s.learner->linear_weights(), scaled_a, scaled_b, raw.row(0).transpose(), raw.row(1).transpose(),
                           feature_table(task.scene.vocabulary, s.feature_set), s.learner->weight_covariance());
    response.body = explanation_to_json(why, a.id, b.id);
    response.body["session"] = id;
    response.body["task"] = t;
    response.body["model_version"] = s.model_updates;
    return response;
  }
  if (n == 6 && action == "ranking") {
    allow("GET");
    response.body = {{"session", id}, {"task", t}, {"status", s.status(t)}, {"model_version", s.model_updates},
                     {"ranking", ranking_json(t)}};
    return response;
  }
  if (action == "meshes" && n == 7) {
    allow("GET");
    // The file is the one the task's scene names (resolved when the scene was read), never a
    // path taken from the request.
    const auto [object, shape] = scene_object_by_key(task.scene, parts[6], std::to_string(t));
    const auto* mesh = std::get_if<Mesh>(shape);
    if (!mesh)
      throw ApiError(404, object + " of task " + std::to_string(t) + " is a " + shape_type_name(*shape) + ", not a mesh",
                     "object");
    if (!std::filesystem::is_regular_file(mesh->resolved_path))
      throw ApiError(404, "the mesh file of " + object + " is no longer found", "object");
    set_file_body(mesh->resolved_path, response.raw, response.content_type);
    return response;
  }
  if (action == "trajectories" && (n == 6 || n == 7)) {
    allow("GET");
    if (n == 6) {
      response.body = trajectory_set_to_json(task.scene.name, *task.robot, task.trajectories, nlohmann::json::object());
      return response;
    }
    response.body = trajectory_to_json(task.trajectory(parts[6], "trajectory"));
    return response;
  }
  return feedback(t);
}

}  // namespace coactive
