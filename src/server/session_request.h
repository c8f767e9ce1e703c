// The context of one request to a session's routes (its lock held by the caller): the
// request, the session, and what every route of a session uses (its JSON forms, the commit of
// an event). Shared by session_routes.cpp (the session itself, its model, undo), session_files.cpp
// (the robot's files and the scene meshes), task_routes.cpp (tasks, rankings, explanations,
// trajectories) and feedback_routes.cpp (re-rank, waypoint, satisfied, cross scores). Not installed.
#pragma once

#include "service_parts.h"

namespace coactive {

struct Service::SessionRequest {
  Service& service;
  const std::string& method;
  const std::vector<std::string>& parts;
  const nlohmann::json& body;
  const std::map<std::string, std::string>& query;
  Session& s;
  const std::string& id;

  using TaskState = server_detail::TaskState;

  void allow(const char* wanted) const {
    if (method != wanted) throw ApiError(405, method + " is not allowed here; use " + wanted);
  }
  /// The candidates in the order shown, each with its score; under a Gaussian belief also the
  /// score's standard deviation, and for a learner choosing its questions the information its
  /// comparison with the top would give.
  nlohmann::json ranking_json(std::size_t t) const;
  nlohmann::json task_summary(std::size_t t) const;
  nlohmann::json session_json() const;
  /// The task a path segment names (404 otherwise).
  std::size_t task_index(const std::string& text) const;
  /// Commits an event with the model after it (and a checkpoint every model_snapshot_interval
  /// events), after the last event this process has seen; returns it as stored.
  EventRecord commit(EventRecord event, EventSideEffects effects);
  /// An event on task t, presented with the task's current ranking (its top first).
  EventRecord ranked_event(std::size_t t, const char* kind) const;
  /// 409 unless t is the current, unsatisfied task.
  void require_current(std::size_t t) const;

  // The routes, each for the paths its file's header names.
  ApiResponse undo();
  ApiResponse robot_file(const std::string& what);
  ApiResponse task_route(std::size_t t);
  ApiResponse feedback(std::size_t t);

 private:
  ApiResponse rerank(std::size_t t, const JsonField& request);
  ApiResponse waypoint(std::size_t t, const JsonField& request);
  ApiResponse waypoint_preview(std::size_t t, const JsonField& request);
  std::pair<const Trajectory*, std::size_t> waypoint_target(TaskState& task, const JsonField& request) const;
  Eigen::VectorXd corrected_configuration(const TaskState& task, const Trajectory& base, std::size_t k,
                                          const JsonField& request, std::string* unreachable) const;
  ApiResponse satisfied(std::size_t t, const JsonField& request);
  ApiResponse neither(std::size_t t, const JsonField& request);
  ApiResponse shown(std::size_t t, const JsonField& request);
  ApiResponse cross(std::size_t t, const JsonField& request);
  std::optional<ApiResponse> stale(std::size_t t, const JsonField& request) const;
};

}  // namespace coactive
