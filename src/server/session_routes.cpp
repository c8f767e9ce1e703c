// The routes of one session (GET /api/sessions/{id} and below): its state, events, model,
// undo, robot files and meshes, tasks, candidates and every kind of feedback.
#include "service_parts.h"

namespace coactive {

using namespace server_detail;

ApiResponse Service::session_route(const std::string& method, const std::vector<std::string>& parts,
                                   const nlohmann::json& body, const std::map<std::string, std::string>& query,
                                   Session& s) {
  ApiResponse response;
  const std::size_t n = parts.size();
  auto allow = [&](const char* wanted) {
    if (method != wanted) throw ApiError(405, method + " is not allowed here; use " + wanted);
  };
  const std::string& id = s.record.id;

  // The candidates in the order shown, each with its score; under a Gaussian belief also the
  // score's standard deviation, and for a learner choosing its questions the information its
  // comparison with the top would give.
  auto ranking_json = [&](std::size_t t) {
    const CandidateSet set = s.candidate_set(t);
    const Eigen::VectorXd scores = s.learner->score(set);
    const auto order = s.learner->presentation(set, s.seed);
    const auto* bayes = dynamic_cast<const BayesianPreferenceLearner*>(s.learner.get());
    Eigen::VectorXd deviation, gain;
    if (bayes) deviation = bayes->score_deviation(set);
    if (bayes && bayes->options().active) gain = bayes->information_gain(set, order.front());
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t r = 0; r < order.size(); ++r) {
      const auto i = static_cast<Eigen::Index>(order[r]);
      nlohmann::json entry = {{"rank", r + 1},
                              {"id", s.tasks[t]->trajectories[order[r]].id},
                              {"score", scores[i]},
                              {"corrected", order[r] >= s.tasks[t]->base_count}};
      if (bayes) entry["score_sd"] = deviation[i];
      if (gain.size() > 0 && r > 0) entry["information_bits"] = gain[i];
      list.push_back(std::move(entry));
    }
    return list;
  };
  auto task_summary = [&](std::size_t t) {
    const TaskState& task = *s.tasks[t];
    return nlohmann::json{{"index", t},
                          {"label", task.label},
                          {"scene", task.scene.name},
                          {"robot", task.scene.robot.model},
                          {"status", s.status(t)},
                          {"candidates", task.trajectories.size()},
                          {"rerank_feedbacks", s.reranks[t]},
                          {"waypoint_feedbacks", s.waypoints[t]},
                          {"self_score", s.satisfied[t] ? nlohmann::json(s.self_scores[t]) : nlohmann::json()}};
  };
  auto session_json = [&]() {
    nlohmann::json tasks = nlohmann::json::array();
    for (std::size_t t = 0; t < s.tasks.size(); ++t) tasks.push_back(task_summary(t));
    return nlohmann::json{{"id", id},
                          {"user", s.record.user},
                          {"created", s.record.created},
                          {"seed", s.seed},
                          {"candidates", s.candidate_count},
                          {"robot", s.tasks.front()->scene.robot.model},
                          {"current_task", s.current},
                          {"complete", s.current >= s.tasks.size()},
                          {"events", s.events.size()},
                          {"model_version", s.model_updates},
                          {"started_from_model", s.started_from_model},
                          {"learner", s.learner->name()},
                          {"features", feature_set_name(s.feature_set)},
                          {"can_undo", !s.effective.empty()},
                          {"tasks", tasks}};
  };
  auto task_index = [&](const std::string& text) -> std::size_t {
    if (text.empty() || text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos)
      throw ApiError(404, "no task '" + text + "' in session " + id, "task");
    const std::size_t t = std::stoul(text);
    if (t >= s.tasks.size())
      throw ApiError(404, "no task " + text + " in session " + id + " (it has " + std::to_string(s.tasks.size()) + ")", "task");
    return t;
  };
  // Commits an event with the model after it, then answers with the new state of the task.
  auto commit = [&](EventRecord event, EventSideEffects effects) {
    if (s.events.size() >= options_.max_events_per_session)
      throw ApiError(429, "the session has " + std::to_string(options_.max_events_per_session) +
                              " events, its limit: start a new session");
    event.session = id;
    event.created = unix_time();
    // Appended only after the last event this process has seen (another process may have
    // appended to a shared store since).
    effects.expected_last_seq = s.events.empty() ? 0 : s.events.back().seq;
    s.events.push_back(event);
    const std::size_t index = s.events.size() - 1;
    try {
      if (event.kind == "undo") {
        s.replay_all();
      } else {
        s.effective.push_back(index);
        if (event.kind == "waypoint") ++s.waypoint_events;
        s.apply(index);
      }
      if (event.kind == "satisfied") {
        StudyRecord& r = *effects.study;
        const auto t = static_cast<std::size_t>(event.task);
        r.seconds = event.created - s.presented[t];
      }
      // A checkpoint of the model every model_snapshot_interval events (the log is the record).
      const std::size_t interval = std::max<std::size_t>(1, options_.model_snapshot_interval);
      if (s.events.size() % interval == 0)
        effects.model = ModelRecord{id, 0, static_cast<int>(s.model_updates), weights_json(*s.learner, s.model_updates),
                                    event.created};
      s.events.back().seq = store_.append_event(event, effects);
    } catch (...) {
      // Nothing was stored: forget the event and rebuild the state from the log.
      s.events.pop_back();
      s.corrections.erase(index);
      s.replay_all();
      try {
        throw;
      } catch (const StoreConflict& e) {
        throw ApiError(409, std::string("the session changed in another server process since this one read it (") + e.what() +
                                "); nothing was stored: give the feedback again on the current ranking",
                       "model_version");
      }
    }
    return s.events.back();
  };
  // An event on task t, presented with the task's current ranking (its top first).
  auto ranked_event = [&](std::size_t t, const char* kind) {
    EventRecord event;
    event.task = static_cast<int>(t);
    event.kind = kind;
    event.ranking = s.ranking_ids(t);
    event.top = event.ranking.front();
    return event;
  };
  auto require_current = [&](std::size_t t) {
    if (s.satisfied[t]) throw ApiError(409, "task " + std::to_string(t) + " is already satisfied", "task");
    if (t != s.current)
      throw ApiError(409, "task " + std::to_string(t) + " is not the current task (" + std::to_string(s.current) + ")",
                     "task");
  };

  if (n == 3) {
    allow("GET");
    response.body = session_json();
    return response;
  }
  const std::string& what = parts[3];
  if (n == 4 && what == "events") {
    allow("GET");
    nlohmann::json list = nlohmann::json::array();
    for (const EventRecord& e : s.events) list.push_back(event_json(e));
    response.body = {{"session", id}, {"events", list}};
    return response;
  }
  if (what == "model" && (n == 4 || (n == 5 && parts[4] == "export"))) {
    allow("GET");
    const nlohmann::json model = save_model(*s.learner, s.scaling);
    if (n == 5) {
      response.body = model;
      response.headers["Content-Disposition"] = "attachment; filename=\"coactive-model-" + id + ".json\"";
      return response;
    }
    response.body = {{"session", id}, {"version", s.model_updates}, {"events", s.events.size()}, {"model", model}};
    return response;
  }
  if (n == 4 && what == "replay") {
    allow("GET");
    // The replay reads the store and rebuilds independently of this session's state.
    response.body = replay(id, weights_json(*s.learner, s.model_updates));
    return response;
  }
  if (n == 4 && what == "undo") {
    allow("POST");
    if (!body.is_object()) throw ApiError(400, "expected a JSON object or an empty body");
    JsonField(body, kRequest).allow_only({});
    if (s.effective.empty()) throw ApiError(409, "nothing to undo in session " + id);
    const EventRecord undone = s.events[s.effective.back()];
    EventRecord event;
    event.task = undone.task;
    event.kind = "undo";
    event.data = {{"undoes", undone.seq}, {"kind", undone.kind}};
    const auto t = static_cast<std::size_t>(undone.task);
    event.ranking = s.ranking_ids(t);
    event.top = event.ranking.front();
    EventSideEffects effects;
    if (undone.kind == "satisfied") {
      // The cross scores rated the trajectory learned at that satisfaction: they go with it,
      // and the undo event keeps them.
      effects.remove_study_task = undone.task;
      nlohmann::json removed = nlohmann::json::array();
      for (const CrossScoreRecord& c : store_.cross_scores())
        if (c.session == id && c.task == undone.task)
          removed.push_back({{"rater", c.rater}, {"score", c.score}, {"created", c.created}});
      if (!removed.empty()) event.data["removed_cross_scores"] = removed;
    }
    const EventRecord stored = commit(event, effects);
    response.body = {{"event", stored.seq}, {"undone", event_json(undone)}, {"session", session_json()},
                     {"task", t}, {"ranking", ranking_json(t)}};
    return response;
  }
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
      if (const auto path = resolve_mesh_uri(uri, options_.package_paths, std::filesystem::path(robot.urdf_path).parent_path())) {
        set_file_body(*path, response.raw, response.content_type);
        return response;
      }
      throw ApiError(404, uri + " is not found in the package paths", "path");
    }
    throw ApiError(404, "the session's URDFs name no mesh " + uri, "path");
  }
  if (what != "tasks") throw ApiError(404, "no route " + what + " in a session");
  if (n == 4) {
    allow("GET");
    nlohmann::json tasks = nlohmann::json::array();
    for (std::size_t t = 0; t < s.tasks.size(); ++t) tasks.push_back(task_summary(t));
    response.body = {{"session", id}, {"current_task", s.current}, {"tasks", tasks}};
    return response;
  }
  const std::size_t t = task_index(parts[4]);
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
  if (n != 6 || (action != "rerank" && action != "waypoint" && action != "satisfied" && action != "cross"))
    throw ApiError(404, "no route " + action + " in a task");
  allow("POST");
  const JsonField request(body, kRequest);
  require_object(request);
  // Optimistic concurrency: feedback that says which model version it answered (the ranking
  // its user saw) is refused when the model has moved on since (another tab, another server
  // process), with the ranking as it is now.
  auto stale = [&]() -> std::optional<ApiResponse> {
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
  };
  if (action == "rerank") {
    request.allow_only({"chosen", "model_version"});
    if (auto conflict = stale()) return *conflict;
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
  if (action == "waypoint") {
    request.allow_only({"trajectory", "index", "q", "tool", "model_version"});
    if (auto conflict = stale()) return *conflict;
    const std::string base_id = request.at("trajectory").as_nonempty_string();
    const JsonField index_field = request.at("index");
    const bool has_q = request.has("q"), has_tool = request.has("tool");
    if (has_q == has_tool) throw ApiError(400, "give exactly one of \"q\" (joint values) and \"tool\" (a tool pose)", has_q ? "tool" : "q");
    require_current(t);
    if (task.trajectories.size() - task.base_count >= options_.max_corrections_per_task)
      throw ApiError(429, "task " + std::to_string(t) + " has " + std::to_string(options_.max_corrections_per_task) +
                              " corrected trajectories, its limit: re-rank them, undo some or mark the task satisfied");
    const Trajectory& base = task.trajectory(base_id, "trajectory");
    const long long last = static_cast<long long>(base.waypoints.size()) - 2;
    const auto k = static_cast<std::size_t>(integer_field(index_field, 1, last));
    Eigen::VectorXd via;
    if (has_q) {
      via = task.robot->checked_configuration(request.at("q").as_number_array(), kRequest, "q");
    } else {
      const Pose target = pose_from_json(request.at("tool"));
      IkSolver solver(*task.robot);
      IkOptions ik;
      ik.seed = derive_seed(s.seed, 0x1c0ffeeULL + s.events.size());
      ik.initial_guess = base.waypoints[k].q;
      auto workspace = task.world->make_workspace();
      const IkResult result =
          solver.solve(target, ik, [&](const Eigen::VectorXd& q) { return task.world->is_valid(q, workspace); });
      if (!result.success)
        throw ApiError(422, "the corrected tool pose is unreachable without collision: " + result.reason, "tool");
      via = result.q;
    }
    SamplerOptions sampler = server_sampler(s.candidate_count, derive_seed(s.seed, 0xc0117ec7ULL + s.events.size()), 1);
    const CorrectionReport report = replan_through_waypoint(*task.world, base, k, via, sampler);
    if (report.status != CorrectionStatus::kPlanned)
      throw ApiError(422, std::string("re-planning through the corrected waypoint failed (") +
                              correction_status_name(report.status) + "): " + report.message,
                     has_q ? "q" : "tool");
    Trajectory corrected = report.trajectory;
    std::size_t number = s.waypoint_events + 1;
    while (task.index.count("w" + std::to_string(number))) ++number;
    corrected.id = "w" + std::to_string(number);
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
                     {"ranking", ranking_json(t)}};
    return response;
  }
  if (action == "satisfied") {
    request.allow_only({"score", "model_version"});
    const int score = static_cast<int>(integer_field(request.at("score"), 1, 5));
    if (auto conflict = stale()) return *conflict;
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
  if (action == "cross") {
    request.allow_only({"rater", "score"});
    const std::string rater = request.at("rater").as_nonempty_string();
    if (utf8_length(rater) > 100) request.at("rater").fail("at most 100 characters");
    const int score = static_cast<int>(integer_field(request.at("score"), 1, 5));
    if (!s.satisfied[t]) throw ApiError(409, "task " + std::to_string(t) + " is not satisfied yet: nothing learned to rate", "task");
    if (rater == s.record.user)
      throw ApiError(422, "a cross score rates another user's learned trajectory; " + rater + " owns this session", "rater");
    store_.add_cross_score({id, static_cast<int>(t), rater, score, unix_time()});
    response.status = 201;
    response.body = {{"session", id}, {"task", t}, {"rater", rater}, {"score", score}};
    return response;
  }
  throw ApiError(404, "no route " + action + " in a task");
}


}  // namespace coactive
