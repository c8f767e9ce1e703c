// The server's construction (every stored session rebuilt), replay, request parsing and the
// top-level routes; a session's own routes are in session_routes.cpp, the study's in
// study_routes.cpp, new sessions in session_create.cpp.
#include "coactive/server/service.h"

#include "service_parts.h"

namespace coactive {

using namespace server_detail;

ApiError::ApiError(int status, std::string message, std::string field)
    : std::runtime_error(std::move(message)), status_(status), field_(std::move(field)) {}

ApiResponse error_response(int status, const std::string& message, const std::string& field) {
  ApiResponse response;
  response.status = status;
  nlohmann::json error = {{"status", status}, {"message", message}};
  if (!field.empty()) error["field"] = field;
  response.body = {{"error", error}};
  return response;
}

Service::Service(Store& store, ServiceOptions options) : store_(store), options_(std::move(options)) {
  // Nothing is rebuilt here unless asked: a store of many sessions is served at once, each
  // session rebuilt on its first request (wake). Only sessions stored before events recorded
  // the state after them are rebuilt now, for the list.
  std::map<std::string, EventRecord> last;
  for (EventRecord& event : store_.last_events()) last[event.session] = std::move(event);
  std::lock_guard lock(mutex_);
  for (const SessionRecord& record : store_.sessions()) {
    order_.push_back(record.id);
    const auto it = last.find(record.id);
    if (!options_.rebuild_sessions_at_start && keep_dormant(record, it == last.end() ? nullptr : &it->second)) continue;
    // One session that cannot be rebuilt (its scene's mesh file moved away, say) must not
    // take the others down: it is kept aside, its records untouched, until a restart finds
    // what it needs again.
    try {
      sessions_[record.id] = rebuild(record);
    } catch (const std::exception& e) {
      unavailable_[record.id] = {record, e.what()};
    }
  }
  evict_idle();
}

bool Service::keep_dormant(const SessionRecord& record, const EventRecord* last) {
  nlohmann::json after = {{"events", 0}, {"current_task", 0}, {"model_version", 0}};
  if (last) {
    const nlohmann::json recorded = last->data.contains("after") ? last->data.at("after") : nlohmann::json();
    if (!recorded.is_object() || !recorded.contains("events") || !recorded.contains("current_task") ||
        !recorded.contains("model_version"))
      return false;
    after = recorded;
  }
  dormant_[record.id] = Dormant{record, std::move(after)};
  return true;
}

std::shared_ptr<Service::Session> Service::wake(const std::string& id) {
  SessionRecord record;
  {
    std::lock_guard lock(mutex_);
    if (const auto it = sessions_.find(id); it != sessions_.end()) return it->second;
    const auto it = dormant_.find(id);
    if (it == dormant_.end()) return nullptr;
    record = it->second.record;
  }
  // Two first requests of one session may both rebuild it; the first one done is kept. Not
  // when it was deleted meanwhile, or found unavailable by another request.
  return rebuild_and_serve(record, [&] { return dormant_.erase(id) > 0; });
}

std::shared_ptr<Service::Session> Service::rebuild_and_serve(const SessionRecord& record,
                                                             const std::function<bool()>& claim) {
  std::shared_ptr<Session> built;
  std::string failure;
  try {
    built = rebuild(record);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  std::lock_guard lock(mutex_);
  if (const auto it = sessions_.find(record.id); it != sessions_.end()) return it->second;
  if (!claim()) return nullptr;
  if (!built) {
    unavailable_.emplace(record.id, std::make_pair(record, failure));
    return nullptr;
  }
  built->last_used = ++use_clock_;
  sessions_.emplace(record.id, built);
  evict_idle();  // not this one: `built` still holds it
  return built;
}

void Service::evict_idle() {
  const std::size_t limit = std::max<std::size_t>(1, options_.max_loaded_sessions);
  while (sessions_.size() > limit) {
    // Held by no request: only this map has it (every other copy is taken under mutex_).
    auto victim = sessions_.end();
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it)
      if (it->second.use_count() == 1 && (victim == sessions_.end() || it->second->last_used < victim->second->last_used))
        victim = it;
    if (victim == sessions_.end()) return;  // every one is in use: over the limit until they are done
    const Session& s = *victim->second;
    dormant_[victim->first] = Dormant{s.record, s.state_after()};
    sessions_.erase(victim);
  }
}

Service::~Service() = default;

std::size_t Service::session_count() const {
  // Every process's sessions count against the limit of a shared store.
  if (store_.shared()) return static_cast<std::size_t>(store_.count("sessions"));
  std::lock_guard lock(mutex_);
  return sessions_.size() + unavailable_.size() + dormant_.size();
}

std::size_t Service::loaded_session_count() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

std::map<std::string, std::string> Service::unavailable_sessions() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::string> out;
  for (const auto& [id, entry] : unavailable_) out[id] = entry.second;
  return out;
}

std::shared_ptr<Service::Session> Service::find(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    if (const auto it = sessions_.find(id); it != sessions_.end()) {
      it->second->last_used = ++use_clock_;
      return it->second;
    }
  }
  // Stored and not rebuilt yet; or created by another server process on the shared store
  // since this one started.
  if (!wake(id) && id.size() <= 64) load_from_store(id);
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  if (it != sessions_.end()) {
    it->second->last_used = ++use_clock_;
    return it->second;
  }
  if (const auto kept = unavailable_.find(id); kept != unavailable_.end())
    throw ApiError(503,
                   "session '" + id + "' could not be restored from the store: " + kept->second.second +
                       " (its records are kept; restart the server once the cause is fixed)",
                   "session");
  throw ApiError(404, "no session '" + id + "'", "session");
}

std::shared_ptr<Service::Session> Service::rebuild(const SessionRecord& record, std::optional<std::int64_t> up_to_seq) const {
  auto session = std::make_shared<Session>();
  session->record = record;
  const nlohmann::json& spec = record.spec;
  session->seed = spec.at("seed").get<std::uint64_t>();
  session->candidate_count = spec.at("candidates").get<std::size_t>();
  const std::vector<CandidateRecord> candidates = store_.candidates(record.id);
  const auto& tasks = spec.at("tasks");
  if (candidates.size() != tasks.size())
    throw std::runtime_error("session " + record.id + ": " + std::to_string(candidates.size()) + " candidate sets for " +
                             std::to_string(tasks.size()) + " tasks");
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    auto task = std::make_unique<TaskState>();
    task->label = tasks[t].at("label").get<std::string>();
    task->scene_json = tasks[t].at("scene");
    task->scene = parse_scene(task->scene_json, tasks[t].at("source").get<std::string>(),
                              tasks[t].at("directory").get<std::string>());
    task->scene.source = tasks[t].at("source").get<std::string>();
    load_task_world(*task, options_.package_paths);
    if (t == 0) {
      if (spec.contains("features")) session->feature_set = parse_feature_set(spec.at("features").get<std::string>(), "features");
      session->names = feature_names(task->scene.vocabulary, session->feature_set);
      session->scaling = FeatureScaling::from_json(JsonField(spec.at("scaling"), record.id, "scaling"), session->names);
      session->start = stored_start_model(spec, record.id, session->names, task->scene.vocabulary, session->feature_set);
      session->started_from_model = spec.contains("initial_model");
    }
    task->trajectories = trajectories_from_json(JsonField(candidates[t].trajectories, record.id, "candidates"), *task->world);
    task->base_count = task->trajectories.size();
    for (std::size_t i = 0; i < task->trajectories.size(); ++i) task->index[task->trajectories[i].id] = i;
    task->phi = session->scaling.apply_rows(session->raw_features(*task, task->trajectories, options_.threads));
    task->created = candidates[t].created;
    session->tasks.push_back(std::move(task));
  }
  session->events = store_.events(record.id);
  if (up_to_seq)
    std::erase_if(session->events, [&](const EventRecord& e) { return e.seq > *up_to_seq; });
  session->replay_all();
  return session;
}

nlohmann::json Service::replay(const std::string& id) {
  const std::shared_ptr<Session> live = find(id);
  nlohmann::json live_model;
  {
    std::lock_guard lock(live->mutex);
    live_model = weights_json(*live->learner, live->model_updates);
  }
  return replay(id, live_model);
}

nlohmann::json Service::replay(const std::string& id, const nlohmann::json& live_model) const {
  const auto record = store_.session(id);
  if (!record) throw ApiError(404, "no session '" + id + "'", "session");
  const auto stored = store_.latest_model(id);
  std::shared_ptr<Session> replayed, checkpoint;
  try {
    replayed = rebuild(*record);
    // The stored model version is a checkpoint: the log replayed up to its event.
    checkpoint = stored ? rebuild(*record, stored->seq) : nullptr;
  } catch (const std::exception& e) {  // a scene's file gone since the server started, say
    throw ApiError(503, "session '" + id + "' cannot be rebuilt from the store now: " + e.what(), "session");
  }
  const nlohmann::json replayed_model = weights_json(*replayed->learner, replayed->model_updates);
  const bool stored_equal =
      stored && checkpoint && stored->model == weights_json(*checkpoint->learner, checkpoint->model_updates);
  const bool live_equal = live_model == replayed_model;
  return {{"session", id},
          {"events", replayed->events.size()},
          {"effective_events", replayed->effective.size()},
          {"stored_version", stored ? stored->version : -1},
          {"stored_after_event", stored ? stored->seq : -1},
          {"replayed_version", replayed->model_updates},
          {"stored_equal", stored_equal},
          {"live_equal", live_equal},
          {"equal", stored_equal && live_equal},
          {"model", replayed_model}};
}

ApiResponse Service::handle(const std::string& method, const std::string& path, const std::string& body,
                            const std::map<std::string, std::string>& query) {
  try {
    std::vector<std::string> parts;
    std::stringstream stream(path);
    std::string part;
    while (std::getline(stream, part, '/'))
      if (!part.empty()) parts.push_back(part);
    if (parts.empty() || parts[0] != "api") throw ApiError(404, "no route " + path);
    nlohmann::json parsed = nlohmann::json::object();
    if (method == "POST" || method == "PUT") {
      if (body.size() > kMaxRequestBytes)
        throw ApiError(413, "request body over the limit of " + std::to_string(kMaxRequestBytes) + " bytes");
      if (!body.empty() && body.find_first_not_of(" \t\r\n") != std::string::npos) {
        // A syntax error or a number out of range names no field; a key given twice in one
        // object is named.
        parsed = parse_json_text(body, kRequest);
      }
    }
    return route(method, parts, parsed, query);
  } catch (const ApiError& e) {
    return error_response(e.status(), e.what(), e.field());
  } catch (const InputError& e) {
    // The request's root has no field name: the error then names none.
    const std::string field = e.source() == kRequest && e.field() == "(document)" ? "" : e.field();
    return error_response(400, e.source() == kRequest ? (field.empty() ? e.message() : field + ": " + e.message())
                                                      : e.what(),
                          field);
  } catch (const std::exception& e) {
    return error_response(500, std::string("internal error: ") + e.what());
  }
}

namespace {

/// GET /api: what the server is and its routes.
nlohmann::json api_index() {
  return {{"name", "coactive"},
          {"version", "0.1.0"},
          {"documentation", "docs/api.md"},
          {"max_body_bytes", kMaxRequestBytes},
          {"routes",
           {"GET /api", "GET /api/scenes", "GET /api/sessions", "POST /api/sessions",
            "GET /api/sessions/{id}", "DELETE /api/sessions/{id}", "GET /api/sessions/{id}/archive",
            "GET /api/sessions/{id}/events", "GET /api/sessions/{id}/model",
            "GET /api/sessions/{id}/model/export", "GET /api/sessions/{id}/replay",
            "POST /api/sessions/{id}/undo", "GET /api/sessions/{id}/robot.urdf",
            "GET /api/sessions/{id}/meshes/{package}/{path}", "GET /api/sessions/{id}/files/{path}", "GET /api/sessions/{id}/tasks",
            "GET /api/sessions/{id}/tasks/{t}", "GET /api/sessions/{id}/tasks/{t}/ranking",
            "GET /api/sessions/{id}/tasks/{t}/trajectories",
            "GET /api/sessions/{id}/tasks/{t}/trajectories/{trajectory}",
            "GET /api/sessions/{id}/tasks/{t}/meshes/{object}",
            "POST /api/sessions/{id}/tasks/{t}/rerank", "POST /api/sessions/{id}/tasks/{t}/waypoint",
            "POST /api/sessions/{id}/tasks/{t}/waypoint/preview",
            "POST /api/sessions/{id}/tasks/{t}/satisfied", "POST /api/sessions/{id}/tasks/{t}/neither",
            "POST /api/sessions/{id}/tasks/{t}/cross", "POST /api/sessions/{id}/tasks/{t}/shown",
            "GET /api/study", "GET /api/study.csv", "GET /api/study/table"}}};
}

/// GET /api/scenes: the built-in scenes and the suites' tasks and scenarios (generated with `suite_seed`).
nlohmann::json scene_listing(std::uint64_t suite_seed) {
  nlohmann::json suites = nlohmann::json::array();
  for (const std::string& name : suite_names()) {
    const Suite suite = make_suite(name, suite_seed);
    nlohmann::json tasks = nlohmann::json::array();
    for (const SuiteTask& task : suite.tasks) {
      nlohmann::json scenarios = nlohmann::json::array();
      for (const SuiteScenario& s : task.scenarios) scenarios.push_back(s.id);
      tasks.push_back({{"id", task.id}, {"activity", task.activity}, {"scenarios", scenarios}});
    }
    suites.push_back({{"name", suite.name}, {"robot", suite.robot}, {"tasks", tasks}});
  }
  return {{"scenes", builtin_scene_names()}, {"suites", suites}};
}

}  // namespace

nlohmann::json Service::session_list() {
  // A session that could not be restored is listed from its record, with why; one not
  // rebuilt yet from its record and its last event's "after".
  std::vector<std::shared_ptr<Session>> all;
  std::vector<nlohmann::json> from_records;  // the entries of sessions not in memory
  {
    std::lock_guard lock(mutex_);
    for (const std::string& id : order_) {
      const auto it = sessions_.find(id);
      all.push_back(it == sessions_.end() ? nullptr : it->second);
      if (it != sessions_.end()) {
        from_records.emplace_back();
        continue;
      }
      if (const auto dormant = dormant_.find(id); dormant != dormant_.end()) {
        const SessionRecord& record = dormant->second.record;
        const nlohmann::json& after = dormant->second.after;
        const std::size_t tasks = record.spec.at("tasks").size();
        const std::size_t current = after.at("current_task").get<std::size_t>();
        from_records.push_back({{"id", record.id}, {"user", record.user}, {"created", record.created},
                                {"tasks", tasks}, {"current_task", current}, {"complete", current >= tasks},
                                {"events", after.at("events")}, {"model_version", after.at("model_version")},
                                {"learner", record.spec.value("learner", std::string("tpp"))}});
        continue;
      }
      const auto& [record, why] = unavailable_.at(id);
      from_records.push_back({{"id", record.id},
                              {"user", record.user},
                              {"created", record.created},
                              {"unavailable", why}});
    }
  }
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!all[i]) {
      list.push_back(from_records[i]);
      continue;
    }
    std::shared_ptr<Session> s = all[i];
    try {
      s = current(s);  // another process may have appended to it
    } catch (const ApiError&) {
      continue;  // deleted by another process meanwhile
    }
    std::lock_guard lock(s->mutex);
    list.push_back({{"id", s->record.id}, {"user", s->record.user}, {"created", s->record.created},
                    {"tasks", s->tasks.size()}, {"current_task", s->current},
                    {"complete", s->current >= s->tasks.size()}, {"events", s->events.size()},
                    {"model_version", s->model_updates}, {"learner", s->learner->name()}});
  }
  return {{"sessions", list}};
}

ApiResponse Service::route(const std::string& method, const std::vector<std::string>& parts, const nlohmann::json& body,
                           const std::map<std::string, std::string>& query) {
  ApiResponse response;
  const std::size_t n = parts.size();
  auto allow = [&](const char* wanted) {
    if (method != wanted) throw ApiError(405, method + " is not allowed here; use " + wanted);
  };
  if (n == 1) {
    allow("GET");
    response.body = api_index();
    return response;
  }
  if (parts[1] == "scenes" && n == 2) {
    allow("GET");
    // The same for the server's life (built-in scenes and the suites of one seed): built once.
    static std::mutex listing_mutex;
    static std::map<std::uint64_t, nlohmann::json> listings;
    std::lock_guard lock(listing_mutex);
    auto it = listings.find(options_.suite_seed);
    if (it == listings.end()) it = listings.emplace(options_.suite_seed, scene_listing(options_.suite_seed)).first;
    response.body = it->second;
    return response;
  }
  if (parts[1] == "study" || parts[1] == "study.csv") return study_route(method, parts);
  if (parts[1] != "sessions") throw ApiError(404, "no route /" + parts[0] + "/" + parts[1]);
  if (n == 2) {
    if (method == "POST") {
      response.status = 201;
      const nlohmann::json created = create_session(body);
      const std::string id = created.at("id").get<std::string>();
      response.body = route("GET", {"api", "sessions", id}, {}, {}).body;
      // Only its creator learns the participant's key (the session's own routes never show it).
      response.body["participant_key"] = created.at("participant_key");
      response.body["participant_link"] = created.at("participant_link");
      return response;
    }
    allow("GET");
    sync_from_store();  // on a shared store, every process's sessions
    response.body = session_list();
    return response;
  }

  if (n == 3 && method == "DELETE") {
    remove(parts[2]);
    response.body = {{"deleted", parts[2]}};
    return response;
  }
  if (n == 4 && parts[3] == "archive") {
    allow("GET");
    response.body = archive(parts[2]);
    return response;
  }
  // On a shared store another process may append between this one's catching up and its own
  // append: a conflict (409 naming model_version). Feedback that did not pin a model_version
  // is to be applied to the model as it is, so it is given again on the session as it now is
  // (a few times at most, for a session taught fast on several processes at once).
  const bool pinned = body.is_object() && body.contains("model_version");
  for (int attempt = 1;; ++attempt) {
    const std::shared_ptr<Session> session = current(find(parts[2]));
    std::lock_guard lock(session->mutex);
    if (session->deleted) throw ApiError(404, "no session '" + parts[2] + "' (it was deleted)", "session");
    try {
      return session_route(method, parts, body, query, *session);
    } catch (const ApiError& e) {
      if (e.status() != 409 || e.field() != "model_version" || pinned || !store_.shared() || attempt >= 5) throw;
    }
  }
}

}  // namespace coactive
