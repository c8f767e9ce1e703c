// New sessions (POST /api/sessions: tasks, scenes confined to the scene directories, sampling,
// scaling, random ids and participant keys), their archive and deletion.
#include "service_parts.h"

namespace coactive {

using namespace server_detail;

namespace {

/// The learner a request names (`learner`), if it names one: a learner that learns in sessions.
std::optional<std::string> session_learner_name(const JsonField& body) {
  if (!body.has("learner")) return std::nullopt;
  const std::string name = body.at("learner").as_nonempty_string();
  if (name == "mmp-online")
    body.at("learner").fail("mmp-online re-solves its structural SVM over every feedback so far, so a session's "
                            "replay would grow with the square of its events; sessions learn with tpp, tpp-averaged, "
                            "bayes, bayes-blocks or bayes-active");
  if (name == "bayes-kernel")
    body.at("learner").fail("bayes-kernel keeps a belief over its features and 512 random ones (a model of several "
                            "megabytes), too large to snapshot in a session's events; sessions learn with tpp, "
                            "tpp-averaged, bayes, bayes-blocks or bayes-active");
  if (!is_session_learner(name))
    body.at("learner").fail("'" + name + "' is not a learner sessions learn with (tpp, tpp-averaged, bayes, "
                            "bayes-blocks or bayes-active)");
  return name;
}

/// The saved model a request starts from (`model`): a learner that learns on, its feature set
/// (the one its scaling's names are), which `learner` and `features`, when given, must agree with.
std::unique_ptr<Learner> request_start_model(const JsonField& body, const AttributeVocabulary& vocabulary,
                                             const std::optional<std::string>& learner_name,
                                             const std::optional<FeatureSet>& features_asked, FeatureScaling& scaling,
                                             FeatureSet& set) {
  const JsonField model = body.at("model");
  require_object(model);
  // A learner that does not learn on is named before its parameters are read.
  if (model.has("learner") && model.at("learner").value().is_string() &&
      (model.at("learner").value() == "mmp-online" || model.at("learner").value() == "oracle-svm" ||
       model.at("learner").value() == "bayes-kernel" || model.at("learner").value() == "oracle-forest"))
    model.at("learner").fail("a saved " + model.at("learner").value().get<std::string>() +
                             " model does not learn on in a session; a session starts from a tpp, tpp-averaged, bayes, "
                             "bayes-blocks or bayes-active model");
  set = feature_set_of_model(model.value(), vocabulary);
  if (features_asked && *features_asked != set)
    body.at("features").fail(std::string("the model is for the ") + feature_set_name(set) + " features, not " +
                             feature_set_name(*features_asked));
  std::unique_ptr<Learner> learner = load_model(model, feature_names(vocabulary, set), scaling);
  if (learner_name && *learner_name != learner->name())
    body.at("learner").fail("the model is a " + learner->name() + " model, not " + *learner_name);
  return learner;
}

/// A task a request names: its label, its scene and the request's field that named it.
struct TaskInput {
  std::string label;
  Scene scene;
  std::string field;
};

/// Reads the tasks of a request to POST /api/sessions: `tasks` (built-in scene names, scene
/// objects, suite tasks), `scene`, or the default scene; errors name the request's fields.
struct TaskInputReader {
  const JsonField& body;
  SceneFiles files;
  const ServiceOptions& options;
  std::optional<std::string> suite_name = std::nullopt;
  std::optional<Suite> suite = std::nullopt;

  std::vector<TaskInput> read() {
    std::vector<TaskInput> inputs;
    if (body.has("scene") && (body.has("tasks") || body.has("suite")))
      body.at("scene").fail(std::string("give either \"scene\" or ") +
                            (body.has("tasks") ? "\"tasks\"" : "\"suite\" with \"tasks\"") + ", not both");
    if (body.has("suite")) suite_name = body.at("suite").as_nonempty_string();
    if (body.has("tasks")) {
      const JsonField list = body.at("tasks");
      if (!list.value().is_array() || list.array_size() == 0) list.fail("expected a non-empty array of tasks");
      if (list.array_size() > options.max_tasks) list.fail("at most " + std::to_string(options.max_tasks) + " tasks");
      for (std::size_t i = 0; i < list.array_size(); ++i)
        inputs.push_back(scene_input(list.at(i), "tasks[" + std::to_string(i) + "]"));
    } else if (body.has("scene")) {
      const JsonField scene = body.at("scene");
      if (scene.value().is_string()) {
        inputs.push_back(named_scene(scene, "scene", false));
      } else {
        Scene parsed = request_scene(scene, "scene");
        inputs.push_back({parsed.name, std::move(parsed), "scene"});
      }
    } else if (suite_name) {
      body.at("tasks");  // a suite needs its task ids
    } else {
      Scene scene = default_scene();
      inputs.push_back({scene.name, std::move(scene), "scene"});
    }
    return inputs;
  }

  TaskInput suite_scene(const std::string& name, const std::string& task_id, const std::optional<std::string>& scenario,
                        const std::string& field) {
    if (!suite || suite->name != name) {
      try {
        suite = make_suite(name, options.suite_seed);
      } catch (const InputError& e) {
        throw ApiError(400, e.message(), field + ".suite");
      }
    }
    for (const SuiteTask& task : suite->tasks) {
      if (task.id != task_id) continue;
      for (const SuiteScenario& s : task.scenarios)
        if (!scenario || s.id == *scenario) return {name + "/" + task.id + "/" + s.id, s.scene, field};
      throw ApiError(404, "suite task " + task_id + " has no scenario '" + scenario.value_or("") + "'", field + ".scenario");
    }
    throw ApiError(404, "suite " + name + " has no task '" + task_id + "'", field + ".task");
  }

  /// A scene given inline: its errors name the request's field (tasks[1].scene.objects[0]...).
  Scene request_scene(const JsonField& value, const std::string& field) const {
    if (!value.value().is_object()) value.fail("expected a scene object or the name of a built-in scene");
    if (files == SceneFiles::kConfined) confine_scene_files(value.value(), options.scene_directories, field);
    try {
      return parse_scene(value.value(), kRequest, std::filesystem::current_path());
    } catch (const InputError& e) {
      if (e.source() != kRequest) throw;
      throw InputError(kRequest, e.field() == "(document)" || e.field().empty() ? field : field + "." + e.field(), e.message());
    }
  }

  TaskInput named_scene(const JsonField& value, const std::string& field, bool suite_ids) {
    const std::string name = value.as_nonempty_string();
    if (suite_ids && suite_name) return suite_scene(*suite_name, name, std::nullopt, field);
    const auto names = builtin_scene_names();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw ApiError(404, "no built-in scene '" + name + "'", field);
    Scene scene = builtin_scene(name);
    return {scene.name, std::move(scene), field};
  }

  TaskInput scene_input(const JsonField& value, const std::string& field) {
    if (value.value().is_string()) return named_scene(value, field, true);
    require_object(value);
    if (value.has("suite") || value.has("task")) {
      value.allow_only({"suite", "task", "scenario"});
      const std::string name = value.has("suite") ? value.at("suite").as_nonempty_string() : suite_name.value_or("");
      if (name.empty()) value.fail("a suite task needs \"suite\"");
      std::optional<std::string> scenario;
      if (value.has("scenario")) scenario = value.at("scenario").as_nonempty_string();
      return suite_scene(name, value.at("task").as_nonempty_string(), scenario, field);
    }
    value.allow_only({"scene"});
    const JsonField scene = value.at("scene");
    if (scene.value().is_string()) return named_scene(scene, field + ".scene", false);
    Scene parsed = request_scene(scene, field + ".scene");
    return {parsed.name, std::move(parsed), field + ".scene"};
  }
};

/// Checks a task (robot, start and goal against its scene) and samples its candidates with
/// the server's deterministic budgets: the task's candidates become the parsed copy of the
/// document the store keeps (so that a restarted server computes exactly the same features),
/// `spec` its entry in the session's spec; returns the document.
nlohmann::json sample_candidates(TaskState& task, std::uint64_t seed, std::size_t count, std::size_t threads,
                                 const std::string& field, nlohmann::json& spec) {
  Eigen::VectorXd start;
  try {
    start = validate_task(*task.world);
  } catch (const InputError& e) {
    throw ApiError(400, e.what(), field);
  }
  const SampleReport report = sample_trajectories(*task.world, start, server_sampler(count, seed, threads));
  if (report.trajectories.size() < 2)
    throw ApiError(422, "cannot sample candidates for " + task.label + ": " + sample_status_name(report.status) +
                            (report.message.empty() ? "" : ": " + report.message), field);
  nlohmann::json document = trajectory_set_to_json(task.scene.name, *task.robot, report.trajectories,
                                                   {{"status", sample_status_name(report.status)}});
  task.trajectories = trajectories_from_json(JsonField(document, kRequest, "candidates"), *task.world);
  task.base_count = task.trajectories.size();
  for (std::size_t i = 0; i < task.trajectories.size(); ++i) task.index[task.trajectories[i].id] = i;
  task.scene_json = scene_to_json(task.scene);
  spec = {{"label", task.label},
          {"scene", task.scene_json},
          {"source", task.scene.source},
          {"directory", task.scene.directory.string()},
          {"found", report.trajectories.size()}};
  return document;
}

}  // namespace

nlohmann::json Service::create_session(const nlohmann::json& request, SceneFiles files) {
  const JsonField body(request, kRequest);
  require_object(body);
  body.allow_only({"user", "seed", "candidates", "tasks", "scene", "suite", "robot", "model", "learner", "features"});
  const std::string user = body.has("user") ? body.at("user").as_nonempty_string() : std::string("guest");
  if (utf8_length(user) > 100) body.at("user").fail("at most 100 characters");
  const std::uint64_t seed =
      body.has("seed") ? static_cast<std::uint64_t>(integer_field(body.at("seed"), 0, (1LL << 53))) : 1;
  const std::size_t count = body.has("candidates")
                                ? static_cast<std::size_t>(integer_field(body.at("candidates"), 2,
                                                                         static_cast<long long>(options_.max_candidates)))
                                : options_.candidates;

  if (session_count() >= options_.max_sessions)
    throw ApiError(429, "the server holds " + std::to_string(options_.max_sessions) +
                            " sessions, its limit: archive and delete some (DELETE /api/sessions/{id})");

  // The tasks: scenes (JSON or built-in names) or tasks of a suite.
  std::vector<TaskInput> inputs = TaskInputReader{body, files, options_}.read();

  if (inputs.size() * count > options_.max_session_candidates)
    throw ApiError(413, std::to_string(inputs.size()) + " tasks of " + std::to_string(count) + " candidates would be " +
                            std::to_string(inputs.size() * count) + " candidates, over the limit of " +
                            std::to_string(options_.max_session_candidates) + " per session",
                   "candidates");
  auto session = std::make_shared<Session>();
  session->seed = seed;
  session->candidate_count = count;
  const std::optional<std::string> learner_name = session_learner_name(body);
  std::optional<FeatureSet> features_asked;
  if (body.has("features")) features_asked = parse_feature_set(body.at("features").as_nonempty_string(), "features");
  std::unique_ptr<Learner> start_model;
  FeatureScaling start_scaling;
  std::vector<nlohmann::json> task_specs;
  std::vector<nlohmann::json> candidate_docs;
  std::vector<Eigen::MatrixXd> raw_features;
  for (std::size_t t = 0; t < inputs.size(); ++t) {
    auto task = std::make_unique<TaskState>();
    task->label = inputs[t].label;
    task->scene = std::move(inputs[t].scene);
    const std::string& field = inputs[t].field;
    try {
      load_task_world(*task, options_.package_paths);
    } catch (const InputError& e) {
      throw ApiError(400, e.what(), field);
    }
    if (body.has("robot") && body.at("robot").as_nonempty_string() != task->scene.robot.model)
      throw ApiError(400, "the scene of " + field + " is for robot '" + task->scene.robot.model + "', not '" +
                              body.at("robot").as_string() + "'", "robot");
    if (t == 0) {
      // A saved model to start from (GET .../model/export, coactive train): checked before any
      // sampling; its scaling replaces the one fitted on the first task, its feature set and
      // learner become the session's.
      if (body.has("model")) {
        start_model = request_start_model(body, task->scene.vocabulary, learner_name, features_asked, start_scaling,
                                          session->feature_set);
      } else {
        session->feature_set = features_asked.value_or(FeatureSet::kPaper);
        start_model = fresh_session_learner(learner_name.value_or("tpp"), task->scene.vocabulary, session->feature_set);
      }
      session->names = feature_names(task->scene.vocabulary, session->feature_set);
    } else if (feature_names(task->scene.vocabulary, session->feature_set) != session->names) {
      throw ApiError(400, "its attribute vocabulary differs from the first task's: one model cannot rank both", field);
    }
    nlohmann::json spec;
    candidate_docs.push_back(sample_candidates(*task, derive_seed(seed, t), count, options_.threads, field, spec));
    raw_features.push_back(session->raw_features(*task, task->trajectories, options_.threads));
    task_specs.push_back(std::move(spec));
    session->tasks.push_back(std::move(task));
  }
  // The first task is presented now, when its candidates are ready.
  const double created = unix_time();
  for (auto& task : session->tasks) task->created = created;
  session->started_from_model = body.has("model");
  if (session->started_from_model) {
    session->scaling = start_scaling;
  } else {
    const FeatureScaling fitted = FeatureScaling::fit(raw_features.front(), session->names);
    session->scaling = FeatureScaling::from_json(JsonField(fitted.to_json(), kRequest, "scaling"), session->names);
  }
  for (std::size_t t = 0; t < session->tasks.size(); ++t) {
    session->tasks[t]->phi = session->scaling.apply_rows(raw_features[t]);
    if (session->started_from_model && !(session->tasks[t]->phi * start_model->linear_weights()).allFinite())
      throw ApiError(400, "the model's scores of the candidates of " + session->tasks[t]->label +
                              " are not finite numbers (its weights or scaling are too large)", "model");
  }

  nlohmann::json spec = {{"user", user},
                         {"seed", seed},
                         {"candidates", count},
                         {"tasks", task_specs},
                         {"scaling", session->scaling.to_json()},
                         {"learner", start_model->name()},
                         {"features", feature_set_name(session->feature_set)}};
  // The starting model as the spec keeps it; the session learns from that copy, so a
  // restarted server starts from exactly the same state.
  if (session->started_from_model) spec["initial_model"] = save_model(*start_model, session->scaling);
  return store_new_session(session, std::move(spec), std::move(candidate_docs), created);
}

nlohmann::json Service::store_new_session(const std::shared_ptr<Session>& session, nlohmann::json spec,
                                          std::vector<nlohmann::json> candidate_docs, double created) {
  // The participant's key goes to the creator alone; the store keeps its SHA-256, so that an
  // archive or a copy of the database does not open the session.
  const std::string key = random_hex(16);
  spec["participant_key_sha256"] = sha256_hex(key);
  std::lock_guard lock(mutex_);
  if ((store_.shared() ? static_cast<std::size_t>(store_.count("sessions")) : sessions_.size() + unavailable_.size() + dormant_.size()) >=
      options_.max_sessions)  // others were created meanwhile
    throw ApiError(429, "the server holds " + std::to_string(options_.max_sessions) + " sessions, its limit");
  // Unguessable: knowing one session's id tells nothing of another's.
  std::string id;
  do id = "s" + random_hex(16);
  while (sessions_.count(id) || unavailable_.count(id) || dormant_.count(id));
  const std::string user = spec.at("user");
  session->record = {id, user, created, std::move(spec)};
  session->start = stored_start_model(session->record.spec, id, session->names, session->tasks.front()->scene.vocabulary,
                                      session->feature_set);
  session->replay_all();
  std::vector<CandidateRecord> records;
  for (std::size_t t = 0; t < candidate_docs.size(); ++t)
    records.push_back({id, static_cast<int>(t), created, std::move(candidate_docs[t])});
  store_.create_session(session->record, records, {id, 0, 0, weights_json(*session->learner, 0), created});
  session->last_used = ++use_clock_;
  sessions_[id] = session;
  order_.push_back(id);
  evict_idle();
  return {{"id", id}, {"participant_key", key}, {"participant_link", "/?session=" + id + "&token=" + key}};
}

nlohmann::json Service::archive(const std::string& id) const {
  const auto record = store_.session(id);
  if (!record) throw ApiError(404, "no session '" + id + "'", "session");
  nlohmann::json candidates = nlohmann::json::array();
  for (const CandidateRecord& c : store_.candidates(id))
    candidates.push_back({{"task", c.task}, {"created", c.created}, {"trajectories", c.trajectories}});
  nlohmann::json events = nlohmann::json::array();
  for (const EventRecord& e : store_.events(id))
    events.push_back({{"seq", e.seq}, {"task", e.task}, {"kind", e.kind}, {"ranking", e.ranking}, {"top", e.top},
                      {"chosen", e.chosen}, {"data", e.data}, {"created", e.created}});
  nlohmann::json models = nlohmann::json::array();
  for (const ModelRecord& m : store_.models(id))
    models.push_back({{"seq", m.seq}, {"version", m.version}, {"model", m.model}, {"created", m.created}});
  nlohmann::json study = nlohmann::json::array();
  for (const StudyRecord& r : store_.study_records())
    if (r.session == id)
      study.push_back({{"task", r.task}, {"user", r.user}, {"scene", r.scene}, {"reranks", r.reranks},
                       {"waypoints", r.waypoints}, {"seconds", r.seconds}, {"self_score", r.self_score}, {"top", r.top}});
  nlohmann::json cross = nlohmann::json::array();
  for (const CrossScoreRecord& c : store_.cross_scores())
    if (c.session == id)
      cross.push_back({{"task", c.task}, {"rater", c.rater}, {"score", c.score}, {"created", c.created}});
  return {{"format", "coactive-session-archive"},
          {"version", 1},
          {"session", {{"id", record->id}, {"user", record->user}, {"created", record->created}, {"spec", record->spec}}},
          {"candidates", candidates},
          {"events", events},
          {"models", models},
          {"study", study},
          {"cross_scores", cross}};
}

void Service::remove(const std::string& id) {
  // Held while the store deletes: no request of this session runs in between.
  std::shared_ptr<Session> session;
  {
    std::lock_guard lock(mutex_);
    if (const auto it = sessions_.find(id); it != sessions_.end()) session = it->second;
    else if (!unavailable_.count(id) && !dormant_.count(id)) throw ApiError(404, "no session '" + id + "'", "session");
  }
  std::unique_lock<std::mutex> session_lock;
  if (session) session_lock = std::unique_lock<std::mutex>(session->mutex);
  if (!store_.delete_session(id)) throw ApiError(404, "no session '" + id + "'", "session");
  if (session) session->deleted = true;
  std::lock_guard lock(mutex_);
  sessions_.erase(id);
  unavailable_.erase(id);
  dormant_.erase(id);
  order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
}

std::optional<std::string> Service::session_of_participant_key(const std::string& key) {
  if (key.empty()) return std::nullopt;
  auto lookup = [&]() {
    std::lock_guard lock(mutex_);
    std::optional<std::string> found;
    const std::string hashed = sha256_hex(key);
    auto check = [&](const std::string& id, const nlohmann::json& spec) {
      if (spec.contains("participant_key_sha256") && spec["participant_key_sha256"].is_string() &&
          same_secret(spec["participant_key_sha256"].get<std::string>(), hashed))
        found = id;
      // Sessions stored before the keys were hashed keep the key itself.
      if (spec.contains("participant_key") && spec["participant_key"].is_string() &&
          same_secret(spec["participant_key"].get<std::string>(), key))
        found = id;
    };
    for (const auto& [id, session] : sessions_) check(id, session->record.spec);
    for (const auto& [id, entry] : unavailable_) check(id, entry.first.spec);
    for (const auto& [id, entry] : dormant_) check(id, entry.record.spec);
    return found;
  };
  std::optional<std::string> found = lookup();
  // A session another server process created on the shared store.
  if (!found && store_.shared()) {
    sync_from_store();
    found = lookup();
  }
  return found;
}

std::string random_hex(std::size_t bytes) {
  std::vector<unsigned char> data(bytes);
  std::size_t filled = 0;
  while (filled < bytes) {
    const ssize_t n = getrandom(data.data() + filled, bytes - filled, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("the system's entropy cannot be read: ") + std::strerror(errno));
    }
    filled += static_cast<std::size_t>(n);
  }
  static const char* const kDigits = "0123456789abcdef";
  std::string text;
  for (const unsigned char byte : data) {
    text += kDigits[byte >> 4];
    text += kDigits[byte & 15];
  }
  return text;
}

}  // namespace coactive
