// The routes of one session (GET /api/sessions/{id} and below): the dispatcher, the session's
// state, events, model, replay and undo, and the parts of a request every route of a session
// uses (session_request.h). The robot's files are in session_files.cpp, tasks in
// task_routes.cpp, feedback in feedback_routes.cpp.
#include "session_request.h"

namespace coactive {

using namespace server_detail;

nlohmann::json Service::SessionRequest::ranking_json(std::size_t t) const {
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
}

nlohmann::json Service::SessionRequest::task_summary(std::size_t t) const {
  const TaskState& task = *s.tasks[t];
  return nlohmann::json{{"index", t},
                        {"label", task.label},
                        {"scene", task.scene.name},
                        {"robot", task.scene.robot.model},
                        {"status", s.status(t)},
                        {"candidates", task.trajectories.size()},
                        {"rerank_feedbacks", s.reranks[t]},
                        {"neither_answers", s.neither[t]},
                        {"waypoint_feedbacks", s.waypoints[t]},
                        {"self_score", s.satisfied[t] ? nlohmann::json(s.self_scores[t]) : nlohmann::json()},
                        {"presented", s.presented[t] > 0.0 ? nlohmann::json(s.presented[t]) : nlohmann::json()},
                        {"shown", static_cast<bool>(s.shown[t])}};
}

nlohmann::json Service::SessionRequest::session_json() const {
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
                        {"can_undo", s.undoable().has_value()},
                        {"tasks", tasks}};
}

std::size_t Service::SessionRequest::task_index(const std::string& text) const {
  if (text.empty() || text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos)
    throw ApiError(404, "no task '" + text + "' in session " + id, "task");
  const std::size_t t = std::stoul(text);
  if (t >= s.tasks.size())
    throw ApiError(404, "no task " + text + " in session " + id + " (it has " + std::to_string(s.tasks.size()) + ")", "task");
  return t;
}

EventRecord Service::SessionRequest::commit(EventRecord event, EventSideEffects effects) {
  if (s.events.size() >= service.options_.max_events_per_session)
    throw ApiError(429, "the session has " + std::to_string(service.options_.max_events_per_session) +
                            " events, its limit: start a new session");
  event.session = id;
  event.created = unix_time();
  // Appended only after the last event this process has seen (another process may have
  // appended to a shared store since).
  effects.expected_last_seq = s.events.empty() ? 0 : s.events.back().seq;
  s.events.push_back(event);
  const std::size_t index = s.events.size() - 1;
  try {
    s.apply_last();
    // The state after the event, kept with it: what the list of sessions shows of a session
    // a restarted server has not rebuilt yet.
    event.data["after"] = s.state_after();
    s.events.back().data["after"] = event.data["after"];
    if (event.kind == "satisfied") {
      StudyRecord& r = *effects.study;
      const auto t = static_cast<std::size_t>(event.task);
      r.seconds = event.created - s.presented[t];
    }
    // A checkpoint of the model every model_snapshot_interval events (the log is the record).
    const std::size_t interval = std::max<std::size_t>(1, service.options_.model_snapshot_interval);
    if (s.events.size() % interval == 0)
      effects.model = ModelRecord{id, 0, static_cast<int>(s.model_updates), weights_json(*s.learner, s.model_updates),
                                  event.created};
    s.events.back().seq = service.store_.append_event(event, effects);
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
}

EventRecord Service::SessionRequest::ranked_event(std::size_t t, const char* kind) const {
  EventRecord event;
  event.task = static_cast<int>(t);
  event.kind = kind;
  event.ranking = s.ranking_ids(t);
  event.top = event.ranking.front();
  return event;
}

void Service::SessionRequest::require_current(std::size_t t) const {
  if (s.satisfied[t]) throw ApiError(409, "task " + std::to_string(t) + " is already satisfied", "task");
  if (t != s.current)
    throw ApiError(409, "task " + std::to_string(t) + " is not the current task (" + std::to_string(s.current) + ")",
                   "task");
}

ApiResponse Service::SessionRequest::undo() {
  allow("POST");
  ApiResponse response;
  if (!body.is_object()) throw ApiError(400, "expected a JSON object or an empty body");
  JsonField(body, kRequest).allow_only({});
  const auto undoable = s.undoable();
  if (!undoable) throw ApiError(409, "nothing to undo in session " + id);
  const EventRecord undone = s.events[s.effective[*undoable]];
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
    for (const CrossScoreRecord& c : service.store_.cross_scores())
      if (c.session == id && c.task == undone.task)
        removed.push_back({{"rater", c.rater}, {"score", c.score}, {"created", c.created}});
    if (!removed.empty()) event.data["removed_cross_scores"] = removed;
  }
  const EventRecord stored = commit(event, effects);
  response.body = {{"event", stored.seq}, {"undone", event_json(undone)}, {"session", session_json()},
                   {"task", t}, {"ranking", ranking_json(t)}};
  return response;
}

ApiResponse Service::session_route(const std::string& method, const std::vector<std::string>& parts,
                                   const nlohmann::json& body, const std::map<std::string, std::string>& query,
                                   Session& s) {
  SessionRequest r{*this, method, parts, body, query, s, s.record.id};
  const std::string& id = s.record.id;
  const std::size_t n = parts.size();
  ApiResponse response;
  auto allow = [&](const char* wanted) { r.allow(wanted); };
  auto session_json = [&]() { return r.session_json(); };
  if (n == 3) {
    allow("GET");
    response.body = session_json();
    return response;
  }
  const std::string& what = parts[3];
  if (n == 4 && what == "version") {
    // What a page asks every few seconds to learn that the session changed elsewhere.
    allow("GET");
    nlohmann::json last;
    if (!s.events.empty())
      last = {{"seq", s.events.back().seq}, {"kind", s.events.back().kind}, {"task", s.events.back().task},
              {"created", s.events.back().created}};
    response.body = {{"session", id},
                     {"events", s.events.size()},
                     {"last_event", last},
                     {"model_version", s.model_updates},
                     {"current_task", s.current},
                     {"complete", s.current >= s.tasks.size()}};
    return response;
  }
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
  if (n == 4 && what == "undo") return r.undo();
  if (n == 4 && (what == "robot.urdf")) return r.robot_file(what);
  if (n >= 5 && what == "files") return r.robot_file(what);
  if (n >= 6 && what == "meshes") return r.robot_file(what);
  if (what != "tasks") throw ApiError(404, "no route " + what + " in a session");
  if (n == 4) {
    allow("GET");
    nlohmann::json tasks = nlohmann::json::array();
    for (std::size_t t = 0; t < s.tasks.size(); ++t) tasks.push_back(r.task_summary(t));
    response.body = {{"session", id}, {"current_task", s.current}, {"tasks", tasks}};
    return response;
  }
  return r.task_route(r.task_index(parts[4]));
}

}  // namespace coactive
