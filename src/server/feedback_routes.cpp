// Feedback on a task (POST .../tasks/{t}/rerank, waypoint, satisfied and cross; waypoint/preview
// answers what a correction would do and stores nothing): each checked
// against the model version its user saw, then committed as an event (session_routes.cpp).
#include "session_request.h"

namespace coactive {

using namespace server_detail;

ApiResponse Service::SessionRequest::feedback(std::size_t t) {
  const std::size_t n = parts.size();
  const std::string& action = parts[5];
  const bool preview = n == 7 && action == "waypoint" && parts[6] == "preview";
  if ((n != 6 && !preview) ||
      (action != "rerank" && action != "waypoint" && action != "satisfied" && action != "cross" && action != "neither" &&
       action != "shown"))
    throw ApiError(404, "no route " + action + (n == 7 ? "/" + parts[6] : "") + " in a task");
  allow("POST");
  const JsonField request(body, kRequest);
  require_object(request);
  if (preview) return waypoint_preview(t, request);
  if (action == "rerank") return rerank(t, request);
  if (action == "waypoint") return waypoint(t, request);
  if (action == "satisfied") return satisfied(t, request);
  if (action == "neither") return neither(t, request);
  if (action == "shown") return shown(t, request);
  return cross(t, request);
}

// Optimistic concurrency: feedback that says which model version it answered (the ranking its
// user saw) is refused when the model has moved on since (another tab, another server
// process), with the ranking as it is now.
std::optional<ApiResponse> Service::SessionRequest::stale(std::size_t t, const JsonField& request) const {
  if (!request.has("model_version")) return std::nullopt;
  const long long seen = integer_field(request.at("model_version"), 0, (1LL << 53));
  const long long now = static_cast<long long>(s.model_updates);
  if (seen == now) return std::nullopt;
  ApiResponse conflict = error_response(
      409,
      "the ranking changed since it was shown (model version " + std::to_string(seen) + ", now " + std::to_string(now) +
          "): here is the current one; give the feedback again if it still holds",
      "model_version");
  conflict.body["model_version"] = now;
  conflict.body["task"] = t;
  conflict.body["ranking"] = ranking_json(t);
  return conflict;
}

ApiResponse Service::SessionRequest::rerank(std::size_t t, const JsonField& request) {
  ApiResponse response;
  TaskState& task = s.task(t);
  request.allow_only({"chosen", "model_version"});
  if (auto conflict = stale(t, request)) return *conflict;
  const std::string chosen = request.at("chosen").as_nonempty_string();
  require_current(t);
  task.trajectory(chosen, "chosen");
  EventRecord event = ranked_event(t, "rerank");
  event.chosen = chosen;
  if (chosen == event.top)
    throw ApiError(422, "'" + chosen + "' is already the top trajectory: choose one you prefer to it, or mark the task satisfied",
                   "chosen");
  const EventRecord stored = commit(event, {});
  response.body = {{"event", stored.seq}, {"task", t}, {"model_version", s.model_updates},
                   {"previous_top", stored.top}, {"ranking", ranking_json(t)}};
  return response;
}

// The configuration a waypoint request moves waypoint k of base to: "q" as given, or "tool"
// solved by IK seeded from the waypoint (collision-free solutions only). Empty, with the
// reason in *unreachable, when no such solution exists.
Eigen::VectorXd Service::SessionRequest::corrected_configuration(const TaskState& task, const Trajectory& base,
                                                                 std::size_t k, const JsonField& request,
                                                                 std::string* unreachable) const {
  if (request.has("q")) return task.robot->checked_configuration(request.at("q").as_number_array(), kRequest, "q");
  const Pose target = pose_from_json(request.at("tool"));
  IkSolver solver(*task.robot);
  IkOptions ik;
  ik.seed = derive_seed(s.seed, 0x1c0ffeeULL + s.events.size());
  const Eigen::VectorXd& seed = base.waypoints[k].q;
  ik.initial_guess = seed;
  auto workspace = task.world->make_workspace();
  auto valid = [&](const Eigen::VectorXd& q) { return task.world->is_valid(q, workspace); };
  // Solved from the waypoint's configuration first: a small drag stays on the arm's branch.
  IkOptions local = ik;
  local.max_attempts = 1;
  const IkResult near = solver.solve(target, local, valid);
  if (near.success) return near.q;
  // That solution collides or does not converge: of the valid solutions the restarts find,
  // the nearest to the waypoint's configuration (continuous joints by their shortest turn), so
  // a correction does not swing the arm to another branch when a nearer one exists.
  std::vector<Eigen::VectorXd> found;
  const IkResult result = solver.solve(target, ik, [&](const Eigen::VectorXd& q) {
    if (valid(q)) found.push_back(q);
    return false;
  });
  if (found.empty()) {
    *unreachable = "the corrected tool pose is unreachable without collision: " + result.reason;
    return {};
  }
  auto distance = [&](const Eigen::VectorXd& q) {
    double sum = 0.0;
    for (std::size_t j = 0; j < task.robot->dof(); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const double d = task.robot->joints()[j].continuous() ? std::remainder(q[i] - seed[i], 2 * std::numbers::pi)
                                                            : q[i] - seed[i];
      sum += d * d;
    }
    return sum;
  };
  return *std::min_element(found.begin(), found.end(),
                           [&](const auto& a, const auto& b) { return distance(a) < distance(b); });
}

// The waypoint request's trajectory and index, checked (shared by the correction and its preview).
std::pair<const Trajectory*, std::size_t> Service::SessionRequest::waypoint_target(TaskState& task,
                                                                                   const JsonField& request) const {
  const std::string base_id = request.at("trajectory").as_nonempty_string();
  const JsonField index_field = request.at("index");
  const bool has_q = request.has("q"), has_tool = request.has("tool");
  if (has_q == has_tool) throw ApiError(400, "give exactly one of \"q\" (joint values) and \"tool\" (a tool pose)", has_q ? "tool" : "q");
  const Trajectory& base = task.trajectory(base_id, "trajectory");
  const long long last = static_cast<long long>(base.waypoints.size()) - 2;
  return {&base, static_cast<std::size_t>(integer_field(index_field, 1, last))};
}

ApiResponse Service::SessionRequest::waypoint_preview(std::size_t t, const JsonField& request) {
  ApiResponse response;
  TaskState& task = s.task(t);
  request.allow_only({"trajectory", "index", "q", "tool"});
  const auto [base, k] = waypoint_target(task, request);
  std::string unreachable;
  const Eigen::VectorXd via = corrected_configuration(task, *base, k, request, &unreachable);
  response.body = {{"task", t}, {"trajectory", base->id}, {"index", k}, {"reachable", unreachable.empty()}};
  if (!unreachable.empty()) {
    response.body["reason"] = unreachable;
    return response;
  }
  response.body["q"] = std::vector<double>(via.data(), via.data() + via.size());
  SamplerOptions sampler = server_sampler(s.candidate_count, derive_seed(s.seed, 0xc0117ec7ULL + s.events.size()), 1);
  const CorrectionReport report = replan_through_waypoint(*task.world, *base, k, via, sampler, false);
  if (report.status == CorrectionStatus::kWaypointInvalid) {
    response.body["reachable"] = false;
    response.body["reason"] = report.message;
    return response;
  }
  const bool bent = report.status == CorrectionStatus::kPlanned;
  response.body["bend"] = bent;
  response.body["changed"] = {report.first_changed, report.last_changed};
  if (!bent) {
    response.body["reason"] = "the arm cannot bend its path through this pose without a collision: when sent, the robot "
                              "re-plans the waypoints next to it, which may take a detour";
    return response;
  }
  // The bent path over the waypoints that change (tool and held object), and how far the tool moves.
  nlohmann::json tools = nlohmann::json::array(), objects = nlohmann::json::array();
  double deviation = 0.0;
  for (std::size_t i = report.first_changed; i <= report.last_changed; ++i) {
    const Eigen::Vector3d p = report.trajectory.waypoints[i].tool.translation();
    const Eigen::Vector3d o = report.trajectory.waypoints[i].object.translation();
    tools.push_back({p.x(), p.y(), p.z()});
    objects.push_back({o.x(), o.y(), o.z()});
    deviation = std::max(deviation, (p - base->waypoints[i].tool.translation()).norm());
  }
  response.body["tool_path"] = tools;
  response.body["object_path"] = objects;
  response.body["max_deviation"] = deviation;
  return response;
}

ApiResponse Service::SessionRequest::waypoint(std::size_t t, const JsonField& request) {
  ApiResponse response;
  TaskState& task = s.task(t);
  request.allow_only({"trajectory", "index", "q", "tool", "model_version"});
  if (auto conflict = stale(t, request)) return *conflict;
  const auto [base_pointer, k] = waypoint_target(task, request);
  const Trajectory& base = *base_pointer;
  const std::string base_id = base.id;
  const bool has_q = request.has("q");
  require_current(t);
  if (task.trajectories.size() - task.base_count >= service.options_.max_corrections_per_task)
    throw ApiError(429, "task " + std::to_string(t) + " has " + std::to_string(service.options_.max_corrections_per_task) +
                            " corrected trajectories, its limit: re-rank them, undo some or mark the task satisfied");
  std::string unreachable;
  const Eigen::VectorXd via = corrected_configuration(task, base, k, request, &unreachable);
  if (!unreachable.empty()) throw ApiError(422, unreachable, "tool");
  SamplerOptions sampler = server_sampler(s.candidate_count, derive_seed(s.seed, 0xc0117ec7ULL + s.events.size()), 1);
  const CorrectionReport report = replan_through_waypoint(*task.world, base, k, via, sampler);
  if (report.status != CorrectionStatus::kPlanned)
    throw ApiError(422, std::string("re-planning through the corrected waypoint failed (") +
                            correction_status_name(report.status) + "): " + report.message,
                   has_q ? "q" : "tool");
  Trajectory corrected = report.trajectory;
  // The next free id w1, w2, ... (built with append: GCC 12 warns falsely on "w" + string here).
  auto correction_id = [](std::size_t number) { return std::string("w").append(std::to_string(number)); };
  std::size_t number = s.waypoint_events + 1;
  while (task.index.count(correction_id(number))) ++number;
  corrected.id = correction_id(number);
  EventRecord event = ranked_event(t, "waypoint");
  event.chosen = corrected.id;
  event.data = {{"base", base_id},
                {"index", k},
                {"input", has_q ? "q" : "tool"},
                {"via", std::vector<double>(via.data(), via.data() + via.size())},
                {"via_index", report.via_index},
                {"trajectory", trajectory_set_to_json(task.scene.name, *task.robot, {corrected}, nlohmann::json::object())}};
  const EventRecord stored = commit(event, {});
  response.body = {{"event", stored.seq},
                   {"task", t},
                   {"model_version", s.model_updates},
                   {"previous_top", stored.top},
                   {"trajectory", trajectory_to_json(task.trajectory(corrected.id, "trajectory"))},
                   {"via_index", report.via_index},
                   {"changed", {report.first_changed, report.last_changed}},
                   {"ranking", ranking_json(t)}};
  return response;
}

ApiResponse Service::SessionRequest::satisfied(std::size_t t, const JsonField& request) {
  ApiResponse response;
  TaskState& task = s.task(t);
  request.allow_only({"score", "model_version"});
  const int score = static_cast<int>(integer_field(request.at("score"), 1, 5));
  if (auto conflict = stale(t, request)) return *conflict;
  require_current(t);
  EventRecord event = ranked_event(t, "satisfied");
  event.chosen = event.top;
  event.data = {{"score", score}};
  EventSideEffects effects;
  effects.study = StudyRecord{id, static_cast<int>(t), s.record.user, task.label, s.reranks[t], s.waypoints[t], 0.0,
                              score, event.top};
  const EventRecord stored = commit(event, effects);
  response.body = {{"event", stored.seq}, {"task", t}, {"self_score", score}, {"top", stored.top},
                   {"session", session_json()}};
  return response;
}

// "About equal / neither": the user sees nothing better than the top among the candidates
// shown and is not satisfied with it either. Stored (the study counts it, undo takes it back),
// with the ranking shown; the model does not change: coactive feedback needs an improvement.
ApiResponse Service::SessionRequest::neither(std::size_t t, const JsonField& request) {
  ApiResponse response;
  request.allow_only({"model_version"});
  if (auto conflict = stale(t, request)) return *conflict;
  require_current(t);
  EventRecord event = ranked_event(t, "neither");
  const EventRecord stored = commit(event, {});
  response.body = {{"event", stored.seq}, {"task", t}, {"model_version", s.model_updates}, {"neither_answers", s.neither[t]},
                   {"ranking", ranking_json(t)}};
  return response;
}

// The page displayed task t to its user: the first time since the task became current, the
// task's clock (time to satisfaction) starts now instead of when it became current, so loading
// the page does not count as the participant's time. Later calls store nothing.
ApiResponse Service::SessionRequest::shown(std::size_t t, const JsonField& request) {
  ApiResponse response;
  request.allow_only({});
  require_current(t);
  bool stored = false;
  if (!s.shown[t]) {
    commit(ranked_event(t, "shown"), {});
    stored = true;
  }
  response.body = {{"task", t}, {"stored", stored}, {"presented", s.presented[t]}};
  return response;
}

ApiResponse Service::SessionRequest::cross(std::size_t t, const JsonField& request) {
  ApiResponse response;
  request.allow_only({"rater", "score"});
  const std::string rater = request.at("rater").as_nonempty_string();
  if (utf8_length(rater) > 100) request.at("rater").fail("at most 100 characters");
  const int score = static_cast<int>(integer_field(request.at("score"), 1, 5));
  if (!s.satisfied[t]) throw ApiError(409, "task " + std::to_string(t) + " is not satisfied yet: nothing learned to rate", "task");
  if (rater == s.record.user)
    throw ApiError(422, "a cross score rates another user's learned trajectory; " + rater + " owns this session", "rater");
  service.store_.add_cross_score({id, static_cast<int>(t), rater, score, unix_time()});
  response.status = 201;
  response.body = {{"session", id}, {"task", t}, {"rater", rater}, {"score", score}};
  return response;
}

}  // namespace coactive
