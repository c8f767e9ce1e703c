#include "coactive/server/service.h"

#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cctype>
#include <climits>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <variant>

#include <Eigen/Core>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/json_input.h"
#include "coactive/core/pose.h"
#include "coactive/core/random.h"
#include "coactive/core/resources.h"
#include "coactive/core/scene.h"
#include "coactive/features/features.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/ik.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/suite.h"

namespace coactive {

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

namespace {

constexpr const char* kRequest = "request";

/// One task of a session: its scene, robot, collision world and candidate set (the sampled
/// candidates first, then the corrected trajectories of effective waypoint events).
struct TaskState {
  std::string label;
  nlohmann::json scene_json;
  Scene scene;
  std::unique_ptr<RobotModel> robot;
  std::unique_ptr<CollisionWorld> world;
  std::vector<Trajectory> trajectories;
  std::size_t base_count = 0;
  Eigen::MatrixXd phi;  ///< scaled features, one row per trajectory
  std::map<std::string, std::size_t> index;
  double created = 0.0;

  void truncate(std::size_t count) {
    for (std::size_t i = count; i < trajectories.size(); ++i) index.erase(trajectories[i].id);
    trajectories.resize(count);
    phi.conservativeResize(static_cast<Eigen::Index>(count), phi.cols());
  }
  void add(Trajectory trajectory, const Eigen::VectorXd& row) {
    index[trajectory.id] = trajectories.size();
    trajectories.push_back(std::move(trajectory));
    phi.conservativeResize(phi.rows() + 1, phi.cols());
    phi.row(phi.rows() - 1) = row.transpose();
  }
  const Trajectory& trajectory(const std::string& id, const std::string& field) const {
    const auto it = index.find(id);
    if (it == index.end()) throw ApiError(404, "no trajectory '" + id + "' in task " + label, field);
    return trajectories[it->second];
  }
};

std::vector<std::string> feature_names(const AttributeVocabulary& vocabulary) {
  std::vector<std::string> names;
  for (const FeatureInfo& info : feature_table(vocabulary)) names.push_back(info.name);
  return names;
}

/// Sampler settings of the server: only deterministic budgets end sampling, so a session's
/// seed always gives the same candidates.
SamplerOptions server_sampler(std::size_t count, std::uint64_t seed, std::size_t threads) {
  SamplerOptions sampler;
  sampler.count = count;
  sampler.seed = seed;
  sampler.threads = threads;
  sampler.time_per_trajectory = 600.0;
  sampler.time_budget = 36000.0;
  return sampler;
}

nlohmann::json weights_json(const TrajectoryPreferencePerceptron& learner) {
  const Eigen::VectorXd& w = learner.weights();
  return {{"w", std::vector<double>(w.data(), w.data() + w.size())}, {"updates", learner.updates()}};
}

/// Equality of two strings in a time that depends on their lengths only.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  return difference == 0;
}

/// The files a scene document names, each with its field: the robot's URDF and SRDF, the
/// MoveIt .scene file, mesh shapes.
std::vector<std::pair<std::string, std::string>> named_files(const nlohmann::json& scene) {
  std::vector<std::pair<std::string, std::string>> files;
  auto string_at = [&](const nlohmann::json& object, const char* key, const std::string& field) {
    if (object.is_object() && object.contains(key) && object[key].is_string()) files.emplace_back(field, object[key]);
  };
  if (!scene.is_object()) return files;
  if (scene.contains("robot") && scene["robot"].is_object()) {
    const nlohmann::json& robot = scene["robot"];
    if (robot.contains("model") && robot["model"].is_string() && !is_builtin_robot(robot["model"]))
      files.emplace_back("robot.model", robot["model"]);
    string_at(robot, "srdf", "robot.srdf");
  }
  if (scene.contains("moveit_scene")) string_at(scene["moveit_scene"], "file", "moveit_scene.file");
  if (scene.contains("objects") && scene["objects"].is_array())
    for (std::size_t i = 0; i < scene["objects"].size(); ++i)
      if (scene["objects"][i].is_object() && scene["objects"][i].contains("shape"))
        string_at(scene["objects"][i]["shape"], "file", "objects[" + std::to_string(i) + "].shape.file");
  if (scene.contains("manipulated") && scene["manipulated"].is_object() && scene["manipulated"].contains("shape"))
    string_at(scene["manipulated"]["shape"], "file", "manipulated.shape.file");
  return files;
}

/// Refuses a posted scene that names a file outside `directories`, before anything reads it
/// (so that the answer says nothing of which files exist).
void confine_scene_files(const nlohmann::json& scene, const std::vector<std::filesystem::path>& directories,
                         const std::string& field) {
  for (const auto& [where, named] : named_files(scene)) {
    const std::string name = named.rfind("file://", 0) == 0 ? named.substr(7) : named;  // as shapes read it
    std::error_code error;
    const std::filesystem::path path = std::filesystem::weakly_canonical(std::filesystem::absolute(name), error);
    bool inside = false;
    for (const auto& directory : directories) {
      const std::filesystem::path root = std::filesystem::weakly_canonical(std::filesystem::absolute(directory), error);
      const auto mismatch = std::mismatch(root.begin(), root.end(), path.begin(), path.end());
      inside = inside || (!error && mismatch.first == root.end());
    }
    if (!inside)
      throw ApiError(403,
                     directories.empty()
                         ? "this server takes no files from a posted scene (its operator names the directories it may "
                           "read with --scene-dir)"
                         : "a posted scene may name files under the server's scene directories only",
                     field + "." + where);
  }
}

/// Characters (Unicode code points) of a UTF-8 string.
std::size_t utf8_length(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
  return n;
}

const JsonField& require_object(const JsonField& body) {
  if (!body.value().is_object()) body.fail("expected a JSON object");
  return body;
}

/// A whole number in [lo, hi] read from a field (400 naming it otherwise).
long long integer_field(const JsonField& field, long long lo, long long hi) {
  const nlohmann::json& v = field.value();
  if (!v.is_number()) field.fail("expected a whole number");
  auto range_error = [&] {
    field.fail("must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + v.dump());
  };
  // Integers as written (a double would round 2^53 + 1 to 2^53 and let it pass).
  if (v.is_number_integer()) {
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX)) range_error();
    const long long i = v.is_number_unsigned() ? static_cast<long long>(v.get<std::uint64_t>()) : v.get<long long>();
    if (i < lo || i > hi) range_error();
    return i;
  }
  const double d = field.as_number();
  if (d != std::floor(d)) field.fail("expected a whole number, got " + v.dump());
  if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
    field.fail("must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + v.dump());
  return static_cast<long long>(d);
}

/// The URDF text with every filename="<relative path>" (no URI scheme, not absolute) turned
/// into filename="files/<relative path>".
std::string relative_meshes_to_files_route(const std::string& urdf) {
  std::string out;
  const std::string key = "filename=\"";
  std::size_t at = 0;
  for (;;) {
    const std::size_t found = urdf.find(key, at);
    if (found == std::string::npos) break;
    const std::size_t start = found + key.size();
    const std::size_t end = urdf.find('"', start);
    if (end == std::string::npos) break;
    const std::string value = urdf.substr(start, end - start);
    out += urdf.substr(at, start - at);
    const bool relative = !value.empty() && value.find("://") == std::string::npos && value.front() != '/';
    out += relative ? "files/" + value : value;
    at = end;
  }
  return out + urdf.substr(at);
}

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Joins URL path segments parts[first..] with '/', refusing empty, "." and ".." segments.
std::string joined_file_path(const std::vector<std::string>& parts, std::size_t first) {
  std::string rest;
  for (std::size_t i = first; i < parts.size(); ++i) {
    if (parts[i] == ".." || parts[i] == "." || parts[i].empty())
      throw ApiError(400, "a file path may not contain empty, . or .. segments", "path");
    rest += (rest.empty() ? "" : "/") + parts[i];
  }
  return rest;
}

/// The extension of a mesh file in lower case, without the dot ("stl", "dae", ...; empty
/// without one).
std::string mesh_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The bytes of a mesh file and their content type.
void set_file_body(const std::filesystem::path& path, std::string& raw, std::string& content_type) {
  raw = read_file_bytes(path);
  const std::string format = mesh_format(path);
  content_type = format == "stl"   ? "model/stl"
                 : format == "dae" ? "model/vnd.collada+xml"
                 : format == "obj" ? "model/obj"
                                   : "application/octet-stream";
}

/// The key naming a scene object in the scene mesh route: its index in the scene's objects,
/// or "manipulated" for the carried object.
constexpr const char* kManipulatedKey = "manipulated";

/// The object of `scene` that a scene mesh route's key names: how messages call it and its
/// shape (404, field "object", for a key naming no object).
std::pair<std::string, const Shape*> scene_object_by_key(const Scene& scene, const std::string& key,
                                                         const std::string& task) {
  if (key == kManipulatedKey)
    return {"the carried object (" + scene.manipulated.name + ")", &scene.manipulated.shape};
  if (!key.empty() && key.size() <= 6 && key.find_first_not_of("0123456789") == std::string::npos) {
    const std::size_t i = std::stoul(key);
    if (i < scene.objects.size())
      return {"object " + key + " (" + scene.objects[i].name + ")", &scene.objects[i].shape};
  }
  const std::string objects = scene.objects.empty() ? std::string("the scene has no objects")
                                                    : "its objects are 0.." + std::to_string(scene.objects.size() - 1);
  throw ApiError(404,
                 "no object '" + key + "' in task " + task + " (" + objects + ", and " + kManipulatedKey +
                     " names the carried object)",
                 "object");
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Sample standard deviation (n - 1); 0 for a single value.
double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::string csv_escape(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

/// A session and the state derived from its event log.
struct Service::Session {
  SessionRecord record;
  bool deleted = false;  ///< removed while a request waited for it (under `mutex`)
  std::uint64_t seed = 1;
  std::size_t candidate_count = 0;
  FeatureOptions feature_options;
  FeatureScaling scaling;
  std::vector<std::string> names;
  std::vector<std::unique_ptr<TaskState>> tasks;
  std::vector<EventRecord> events;
  /// The model's weights at the start: empty for w = 0, else those of the saved model the
  /// session was started from (its scaling is then the session's).
  Eigen::VectorXd initial_w;
  /// Corrected trajectories and their scaled features, by event index (computed once).
  std::map<std::size_t, std::pair<Trajectory, Eigen::VectorXd>> corrections;

  // Derived from the events.
  std::vector<std::size_t> effective;  ///< indices of the effective (not undone) events, in order
  std::unique_ptr<TrajectoryPreferencePerceptron> learner;
  std::vector<bool> satisfied;
  std::vector<int> self_scores;
  std::vector<int> reranks, waypoints;
  std::vector<double> presented;  ///< when each task became the current one (0: not yet)
  std::size_t current = 0;        ///< tasks.size() when every task is satisfied
  std::size_t waypoint_events = 0;
  std::mutex mutex;

  TaskState& task(std::size_t t) { return *tasks[t]; }

  Eigen::VectorXd scores(std::size_t t) const {
    const TaskState& task = *tasks[t];
    CandidateSet set{task.label, task.phi, &task.trajectories, &task.scene, task.world.get()};
    return learner->score(set);
  }
  std::vector<std::size_t> order(std::size_t t) const { return rank_by_score(scores(t), seed); }
  std::vector<std::string> ranking_ids(std::size_t t) const {
    std::vector<std::string> ids;
    for (std::size_t i : order(t)) ids.push_back(tasks[t]->trajectories[i].id);
    return ids;
  }

  const std::pair<Trajectory, Eigen::VectorXd>& correction(std::size_t event_index) {
    auto it = corrections.find(event_index);
    if (it != corrections.end()) return it->second;
    const EventRecord& e = events[event_index];
    TaskState& t = *tasks[static_cast<std::size_t>(e.task)];
    const JsonField document(e.data.at("trajectory"), "event " + std::to_string(e.seq), "data.trajectory");
    std::vector<Trajectory> parsed = trajectories_from_json(document, *t.world);
    const Eigen::MatrixXd raw = candidate_features(*t.world, parsed, feature_options, 1);
    Eigen::VectorXd row = scaling.apply(raw.row(0).transpose());
    return corrections.emplace(event_index, std::make_pair(std::move(parsed.front()), std::move(row))).first->second;
  }

  void apply(std::size_t event_index) {
    const EventRecord& e = events[event_index];
    const auto t = static_cast<std::size_t>(e.task);
    TaskState& task = *tasks.at(t);
    if (e.kind == "rerank" || e.kind == "waypoint") {
      FeedbackEvent feedback;
      feedback.context = task.label;
      feedback.kind = e.kind == "rerank" ? "rerank" : "waypoint-correction";
      feedback.phi_top = task.phi.row(static_cast<Eigen::Index>(task.index.at(e.top))).transpose();
      if (e.kind == "rerank") {
        feedback.phi_feedback = task.phi.row(static_cast<Eigen::Index>(task.index.at(e.chosen))).transpose();
        ++reranks[t];
      } else {
        const auto& [trajectory, row] = correction(event_index);
        task.add(trajectory, row);
        feedback.phi_feedback = row;
        ++waypoints[t];
      }
      learner->update(feedback);
    } else if (e.kind == "satisfied") {
      satisfied[t] = true;
      self_scores[t] = e.data.at("score").get<int>();
      current = t + 1;
      if (current < tasks.size()) presented[current] = e.created;
    }
  }

  /// Recomputes every derived field from the event log: undo events cancel the latest
  /// effective event, then the effective events are applied in order from the initial state.
  void replay_all() {
    effective.clear();
    waypoint_events = 0;
    for (std::size_t i = 0; i < events.size(); ++i) {
      if (events[i].kind == "undo") {
        if (!effective.empty()) effective.pop_back();
      } else {
        effective.push_back(i);
      }
      if (events[i].kind == "waypoint") ++waypoint_events;
    }
    learner = std::make_unique<TrajectoryPreferencePerceptron>(names.size());
    if (initial_w.size() > 0) learner->set_weights(initial_w);
    satisfied.assign(tasks.size(), false);
    self_scores.assign(tasks.size(), 0);
    reranks.assign(tasks.size(), 0);
    waypoints.assign(tasks.size(), 0);
    presented.assign(tasks.size(), 0.0);
    if (!presented.empty()) presented[0] = record.created;
    current = 0;
    for (auto& task : tasks) task->truncate(task->base_count);
    for (std::size_t i : effective) apply(i);
  }

  std::string status(std::size_t t) const {
    if (satisfied[t]) return "satisfied";
    return t == current ? "current" : "pending";
  }
};

Service::Service(Store& store, ServiceOptions options) : store_(store), options_(std::move(options)) {
  for (const SessionRecord& record : store_.sessions()) {
    // One session that cannot be rebuilt (its scene's mesh file moved away, say) must not
    // take the others down: it is kept aside, its records untouched, until a restart finds
    // what it needs again.
    try {
      sessions_[record.id] = rebuild(record);
    } catch (const std::exception& e) {
      unavailable_[record.id] = {record, e.what()};
    }
    order_.push_back(record.id);
  }
}

Service::~Service() = default;

std::size_t Service::session_count() const {
  std::lock_guard lock(mutex_);
  return sessions_.size() + unavailable_.size();
}

std::map<std::string, std::string> Service::unavailable_sessions() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::string> out;
  for (const auto& [id, entry] : unavailable_) out[id] = entry.second;
  return out;
}

std::shared_ptr<Service::Session> Service::find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  if (it != sessions_.end()) return it->second;
  if (const auto kept = unavailable_.find(id); kept != unavailable_.end())
    throw ApiError(503,
                   "session '" + id + "' could not be restored when the server started: " + kept->second.second +
                       " (its records are kept; restart the server once the cause is fixed)",
                   "session");
  throw ApiError(404, "no session '" + id + "'", "session");
}

namespace {

/// Loads the robot and collision world of a task's scene.
void load_task_world(TaskState& task, const std::vector<std::filesystem::path>& package_paths) {
  task.robot = std::make_unique<RobotModel>(RobotModel::load(task.scene.robot, task.scene.source, package_paths));
  task.world = std::make_unique<CollisionWorld>(task.scene, *task.robot);
}

}  // namespace

std::shared_ptr<Service::Session> Service::rebuild(const SessionRecord& record) const {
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
      session->names = feature_names(task->scene.vocabulary);
      session->scaling = FeatureScaling::from_json(JsonField(spec.at("scaling"), record.id, "scaling"), session->names);
      if (spec.contains("initial_model")) {
        const JsonField initial(spec.at("initial_model"), record.id, "initial_model");
        const std::vector<double> w = initial.at("w").as_number_array();
        if (w.size() != session->names.size()) initial.at("w").fail("expected one weight per feature");
        session->initial_w = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
      }
    }
    task->trajectories = trajectories_from_json(JsonField(candidates[t].trajectories, record.id, "candidates"), *task->world);
    task->base_count = task->trajectories.size();
    for (std::size_t i = 0; i < task->trajectories.size(); ++i) task->index[task->trajectories[i].id] = i;
    task->phi = session->scaling.apply_rows(
        candidate_features(*task->world, task->trajectories, session->feature_options, options_.threads));
    task->created = candidates[t].created;
    session->tasks.push_back(std::move(task));
  }
  session->events = store_.events(record.id);
  session->replay_all();
  return session;
}

nlohmann::json Service::create_session(const nlohmann::json& request, SceneFiles files) {
  const JsonField body(request, kRequest);
  require_object(body);
  body.allow_only({"user", "seed", "candidates", "tasks", "scene", "suite", "robot", "model"});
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
  struct TaskInput {
    std::string label;
    Scene scene;
    std::string field;
  };
  std::vector<TaskInput> inputs;
  if (body.has("scene") && (body.has("tasks") || body.has("suite")))
    body.at("scene").fail(std::string("give either \"scene\" or ") + (body.has("tasks") ? "\"tasks\"" : "\"suite\" with \"tasks\"") +
                          ", not both");
  std::optional<std::string> suite_name;
  if (body.has("suite")) suite_name = body.at("suite").as_nonempty_string();
  std::optional<Suite> suite;
  auto suite_scene = [&](const std::string& name, const std::string& task_id, const std::optional<std::string>& scenario,
                         const std::string& field) -> TaskInput {
    if (!suite || suite->name != name) {
      try {
        suite = make_suite(name, options_.suite_seed);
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
  };
  // A scene given inline: its errors name the request's field (tasks[1].scene.objects[0]...).
  auto request_scene = [&](const JsonField& value, const std::string& field) -> Scene {
    if (!value.value().is_object()) value.fail("expected a scene object or the name of a built-in scene");
    if (files == SceneFiles::kConfined) confine_scene_files(value.value(), options_.scene_directories, field);
    try {
      return parse_scene(value.value(), kRequest, std::filesystem::current_path());
    } catch (const InputError& e) {
      if (e.source() != kRequest) throw;
      throw InputError(kRequest, e.field() == "(document)" || e.field().empty() ? field : field + "." + e.field(), e.message());
    }
  };
  auto named_scene = [&](const JsonField& value, const std::string& field, bool suite_ids) -> TaskInput {
    const std::string name = value.as_nonempty_string();
    if (suite_ids && suite_name) return suite_scene(*suite_name, name, std::nullopt, field);
    const auto names = builtin_scene_names();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw ApiError(404, "no built-in scene '" + name + "'", field);
    Scene scene = builtin_scene(name);
    return {scene.name, std::move(scene), field};
  };
  auto scene_input = [&](const JsonField& value, const std::string& field) -> TaskInput {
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
  };
  if (body.has("tasks")) {
    const JsonField list = body.at("tasks");
    if (!list.value().is_array() || list.array_size() == 0) list.fail("expected a non-empty array of tasks");
    if (list.array_size() > options_.max_tasks) list.fail("at most " + std::to_string(options_.max_tasks) + " tasks");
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

  if (inputs.size() * count > options_.max_session_candidates)
    throw ApiError(413, std::to_string(inputs.size()) + " tasks of " + std::to_string(count) + " candidates would be " +
                            std::to_string(inputs.size() * count) + " candidates, over the limit of " +
                            std::to_string(options_.max_session_candidates) + " per session",
                   "candidates");
  auto session = std::make_shared<Session>();
  session->seed = seed;
  session->candidate_count = count;
  std::unique_ptr<TrajectoryPreferencePerceptron> start_model;
  FeatureScaling start_scaling;
  long long start_updates = 0;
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
    std::vector<std::string> names = feature_names(task->scene.vocabulary);
    if (t == 0) {
      session->names = names;
      // A saved model to start from (GET .../model/export, coactive train): checked before any
      // sampling; its scaling replaces the one fitted on the first task.
      if (body.has("model")) {
        const JsonField model = body.at("model");
        require_object(model);
        start_model = load_tpp_model(model, names, start_scaling);
        start_updates = model.at("parameters").has("updates")
                            ? integer_field(model.at("parameters").at("updates"), 0, (1LL << 53))
                            : 0;
      }
    } else if (names != session->names) {
      throw ApiError(400, "its attribute vocabulary differs from the first task's: one model cannot rank both", field);
    }
    Eigen::VectorXd start;
    try {
      start = validate_task(*task->world);
    } catch (const InputError& e) {
      throw ApiError(400, e.what(), field);
    }
    const SampleReport report = sample_trajectories(
        *task->world, start, server_sampler(count, derive_seed(seed, t), options_.threads));
    if (report.trajectories.size() < 2)
      throw ApiError(422, "cannot sample candidates for " + task->label + ": " + sample_status_name(report.status) +
                              (report.message.empty() ? "" : ": " + report.message), field);
    // The candidates as the store keeps them: the server always works on the parsed copy, so a
    // restarted server computes exactly the same features.
    nlohmann::json document = trajectory_set_to_json(task->scene.name, *task->robot, report.trajectories,
                                                     {{"status", sample_status_name(report.status)}});
    task->trajectories = trajectories_from_json(JsonField(document, kRequest, "candidates"), *task->world);
    task->base_count = task->trajectories.size();
    for (std::size_t i = 0; i < task->trajectories.size(); ++i) task->index[task->trajectories[i].id] = i;
    raw_features.push_back(candidate_features(*task->world, task->trajectories, session->feature_options, options_.threads));
    task->scene_json = scene_to_json(task->scene);
    task_specs.push_back({{"label", task->label},
                          {"scene", task->scene_json},
                          {"source", task->scene.source},
                          {"directory", task->scene.directory.string()},
                          {"found", report.trajectories.size()}});
    candidate_docs.push_back(std::move(document));
    session->tasks.push_back(std::move(task));
  }
  // The first task is presented now, when its candidates are ready.
  const double created = unix_time();
  for (auto& task : session->tasks) task->created = created;
  if (start_model) {
    session->scaling = start_scaling;
    session->initial_w = start_model->weights();
  } else {
    const FeatureScaling fitted = FeatureScaling::fit(raw_features.front(), session->names);
    session->scaling = FeatureScaling::from_json(JsonField(fitted.to_json(), kRequest, "scaling"), session->names);
  }
  for (std::size_t t = 0; t < session->tasks.size(); ++t) {
    session->tasks[t]->phi = session->scaling.apply_rows(raw_features[t]);
    if (start_model && !(session->tasks[t]->phi * session->initial_w).allFinite())
      throw ApiError(400, "the model's scores of the candidates of " + session->tasks[t]->label +
                              " are not finite numbers (its weights or scaling are too large)", "model");
  }

  {
    std::lock_guard lock(mutex_);
    if (sessions_.size() + unavailable_.size() >= options_.max_sessions)  // others were created meanwhile
      throw ApiError(429, "the server holds " + std::to_string(options_.max_sessions) + " sessions, its limit");
    // Unguessable: knowing one session's id tells nothing of another's.
    std::string id;
    do id = "s" + random_hex(16);
    while (sessions_.count(id) || unavailable_.count(id));
    session->record = {id, user, created,
                       {{"user", user},
                        {"seed", seed},
                        {"candidates", count},
                        {"tasks", task_specs},
                        {"scaling", session->scaling.to_json()},
                        {"participant_key", random_hex(16)}}};
    if (start_model) {
      const Eigen::VectorXd& w = session->initial_w;
      session->record.spec["initial_model"] = {{"w", std::vector<double>(w.data(), w.data() + w.size())},
                                               {"updates", start_updates}};
    }
    session->replay_all();
    std::vector<CandidateRecord> records;
    for (std::size_t t = 0; t < candidate_docs.size(); ++t)
      records.push_back({id, static_cast<int>(t), created, std::move(candidate_docs[t])});
    store_.create_session(session->record, records, {id, 0, 0, weights_json(*session->learner), created});
    sessions_[id] = session;
    order_.push_back(id);
  }
  const std::string key = session->record.spec.at("participant_key");
  return {{"id", session->record.id},
          {"participant_key", key},
          {"participant_link", "/?session=" + session->record.id + "&token=" + key}};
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
    else if (!unavailable_.count(id)) throw ApiError(404, "no session '" + id + "'", "session");
  }
  std::unique_lock<std::mutex> session_lock;
  if (session) session_lock = std::unique_lock<std::mutex>(session->mutex);
  if (!store_.delete_session(id)) throw ApiError(404, "no session '" + id + "'", "session");
  if (session) session->deleted = true;
  std::lock_guard lock(mutex_);
  sessions_.erase(id);
  unavailable_.erase(id);
  order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
}

std::optional<std::string> Service::session_of_participant_key(const std::string& key) const {
  if (key.empty()) return std::nullopt;
  std::lock_guard lock(mutex_);
  std::optional<std::string> found;
  auto check = [&](const std::string& id, const nlohmann::json& spec) {
    if (spec.contains("participant_key") && spec["participant_key"].is_string() &&
        same_secret(spec["participant_key"].get<std::string>(), key))
      found = id;
  };
  for (const auto& [id, session] : sessions_) check(id, session->record.spec);
  for (const auto& [id, entry] : unavailable_) check(id, entry.first.spec);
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

namespace {

nlohmann::json event_json(const EventRecord& e) {
  return {{"seq", e.seq},     {"task", e.task},       {"kind", e.kind},       {"ranking", e.ranking},
          {"top", e.top},     {"chosen", e.chosen},   {"data", e.data},       {"created", e.created}};
}

}  // namespace

nlohmann::json Service::replay(const std::string& id) {
  find(id);
  const auto record = store_.session(id);
  if (!record) throw ApiError(404, "no session '" + id + "'", "session");
  std::shared_ptr<Session> replayed;
  try {
    replayed = rebuild(*record);
  } catch (const std::exception& e) {  // a scene's file gone since the server started, say
    throw ApiError(503, "session '" + id + "' cannot be rebuilt from the store now: " + e.what(), "session");
  }
  const auto stored = store_.latest_model(id);
  const nlohmann::json replayed_model = weights_json(*replayed->learner);
  const bool equal = stored && stored->model == replayed_model;
  return {{"session", id},
          {"events", replayed->events.size()},
          {"effective_events", replayed->effective.size()},
          {"stored_version", stored ? stored->version : -1},
          {"replayed_version", replayed->learner->updates()},
          {"equal", equal},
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

ApiResponse Service::route(const std::string& method, const std::vector<std::string>& parts, const nlohmann::json& body,
                           const std::map<std::string, std::string>& query) {
  ApiResponse response;
  const std::size_t n = parts.size();
  auto allow = [&](const char* wanted) {
    if (method != wanted) throw ApiError(405, method + " is not allowed here; use " + wanted);
  };
  if (n == 1) {
    allow("GET");
    response.body = {{"name", "coactive"},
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
                       "POST /api/sessions/{id}/tasks/{t}/satisfied", "POST /api/sessions/{id}/tasks/{t}/cross",
                       "GET /api/study", "GET /api/study.csv", "GET /api/study/table"}}};
    return response;
  }
  if (parts[1] == "scenes" && n == 2) {
    allow("GET");
    nlohmann::json suites = nlohmann::json::array();
    for (const std::string& name : suite_names()) {
      const Suite suite = make_suite(name, options_.suite_seed);
      nlohmann::json tasks = nlohmann::json::array();
      for (const SuiteTask& task : suite.tasks) {
        nlohmann::json scenarios = nlohmann::json::array();
        for (const SuiteScenario& s : task.scenarios) scenarios.push_back(s.id);
        tasks.push_back({{"id", task.id}, {"activity", task.activity}, {"scenarios", scenarios}});
      }
      suites.push_back({{"name", suite.name}, {"robot", suite.robot}, {"tasks", tasks}});
    }
    response.body = {{"scenes", builtin_scene_names()}, {"suites", suites}};
    return response;
  }
  if (parts[1] == "study" || parts[1] == "study.csv") {
    if (n > 3 || (n == 3 && (parts[1] != "study" || parts[2] != "table"))) throw ApiError(404, "no such route");
    allow("GET");
    const std::vector<StudyRecord> records = store_.study_records();
    std::map<std::pair<std::string, int>, std::vector<double>> cross;
    for (const CrossScoreRecord& c : store_.cross_scores()) cross[{c.session, c.task}].push_back(c.score);
    auto cross_mean = [&](const StudyRecord& r) {
      const auto it = cross.find({r.session, r.task});
      return it == cross.end() ? std::numeric_limits<double>::quiet_NaN() : mean_of(it->second);
    };
    if (parts[1] == "study.csv") {
      std::ostringstream csv;
      csv << std::setprecision(10)
          << "user,session,task,scene,rerank_feedbacks,waypoint_feedbacks,seconds_to_satisfaction,self_score,cross_score,"
             "cross_ratings\n";
      for (const StudyRecord& r : records) {
        const double c = cross_mean(r);
        const auto it = cross.find({r.session, r.task});
        csv << csv_escape(r.user) << "," << r.session << "," << r.task << "," << csv_escape(r.scene) << "," << r.reranks
            << "," << r.waypoints << "," << r.seconds << "," << r.self_score << ",";
        if (std::isfinite(c)) csv << c;
        csv << "," << (it == cross.end() ? 0 : it->second.size()) << "\n";
      }
      response.content_type = "text/csv";
      response.raw = csv.str();
      response.headers["Content-Disposition"] = "attachment; filename=\"coactive-study.csv\"";
      return response;
    }
    // Per user: mean and standard deviation over their satisfied tasks.
    struct Columns {
      std::vector<double> reranks, waypoints, minutes, self, cross;
    };
    std::map<std::string, Columns> users;
    nlohmann::json rows = nlohmann::json::array();
    for (const StudyRecord& r : records) {
      Columns& c = users[r.user];
      c.reranks.push_back(r.reranks);
      c.waypoints.push_back(r.waypoints);
      c.minutes.push_back(r.seconds / 60.0);
      c.self.push_back(r.self_score);
      const double x = cross_mean(r);
      if (std::isfinite(x)) c.cross.push_back(x);
      rows.push_back({{"user", r.user}, {"session", r.session}, {"task", r.task}, {"scene", r.scene},
                      {"rerank_feedbacks", r.reranks}, {"waypoint_feedbacks", r.waypoints},
                      {"seconds_to_satisfaction", r.seconds}, {"self_score", r.self_score},
                      {"cross_score", number_or_null(x)}, {"top", r.top}});
    }
    nlohmann::json summary = nlohmann::json::array();
    std::ostringstream md;
    md << "| user | tasks | # re-ranking feedbacks | # waypoint feedbacks | time to satisfaction (min) | self score | cross score |\n"
       << "|---|---|---|---|---|---|---|\n";
    auto cell = [](const std::vector<double>& v) {
      if (v.empty()) return std::string("-");
      std::ostringstream text;
      text << std::fixed << std::setprecision(1) << mean_of(v) << " ± " << sd_of(v);
      return text.str();
    };
    auto stat = [](const std::vector<double>& v) {
      return nlohmann::json{{"mean", number_or_null(mean_of(v))}, {"sd", number_or_null(sd_of(v))}, {"n", v.size()}};
    };
    for (const auto& [user, c] : users) {
      summary.push_back({{"user", user}, {"tasks", c.reranks.size()}, {"rerank_feedbacks", stat(c.reranks)},
                         {"waypoint_feedbacks", stat(c.waypoints)}, {"minutes_to_satisfaction", stat(c.minutes)},
                         {"self_score", stat(c.self)}, {"cross_score", stat(c.cross)}});
      md << "| " << user << " | " << c.reranks.size() << " | " << cell(c.reranks) << " | " << cell(c.waypoints) << " | "
         << cell(c.minutes) << " | " << cell(c.self) << " | " << cell(c.cross) << " |\n";
    }
    if (n == 3) {
      response.content_type = "text/markdown; charset=utf-8";
      response.raw = md.str();
      return response;
    }
    response.body = {{"records", rows}, {"users", summary}, {"table", md.str()}};
    return response;
  }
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
    // A session that could not be restored is listed from its record, with why.
    std::vector<std::shared_ptr<Session>> all;
    std::vector<nlohmann::json> unavailable;
    {
      std::lock_guard lock(mutex_);
      for (const std::string& id : order_) {
        const auto it = sessions_.find(id);
        all.push_back(it == sessions_.end() ? nullptr : it->second);
        if (it != sessions_.end()) {
          unavailable.emplace_back();
          continue;
        }
        const auto& [record, why] = unavailable_.at(id);
        unavailable.push_back({{"id", record.id},
                               {"user", record.user},
                               {"created", record.created},
                               {"unavailable", why}});
      }
    }
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (!all[i]) {
        list.push_back(unavailable[i]);
        continue;
      }
      const auto& s = all[i];
      std::lock_guard lock(s->mutex);
      list.push_back({{"id", s->record.id}, {"user", s->record.user}, {"created", s->record.created},
                      {"tasks", s->tasks.size()}, {"current_task", s->current},
                      {"complete", s->current >= s->tasks.size()}, {"events", s->events.size()},
                      {"model_version", s->learner->updates()}});
    }
    response.body = {{"sessions", list}};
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
  const std::shared_ptr<Session> session = find(parts[2]);
  std::lock_guard lock(session->mutex);
  if (session->deleted) throw ApiError(404, "no session '" + parts[2] + "' (it was deleted)", "session");
  Session& s = *session;
  const std::string& id = s.record.id;

  auto ranking_json = [&](std::size_t t) {
    const Eigen::VectorXd scores = s.scores(t);
    const auto order = rank_by_score(scores, s.seed);
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t r = 0; r < order.size(); ++r) {
      const Trajectory& traj = s.tasks[t]->trajectories[order[r]];
      list.push_back({{"rank", r + 1},
                      {"id", traj.id},
                      {"score", scores[static_cast<Eigen::Index>(order[r])]},
                      {"corrected", order[r] >= s.tasks[t]->base_count}});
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
                          {"model_version", s.learner->updates()},
                          {"started_from_model", s.initial_w.size() > 0},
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
      effects.model = ModelRecord{id, 0, static_cast<int>(s.learner->updates()), weights_json(*s.learner), event.created};
      s.events.back().seq = store_.append_event(event, effects);
    } catch (...) {
      // Nothing was stored: forget the event and rebuild the state from the log.
      s.events.pop_back();
      s.corrections.erase(index);
      s.replay_all();
      throw;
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
    response.body = {{"session", id}, {"version", s.learner->updates()}, {"events", s.events.size()}, {"model", model}};
    return response;
  }
  if (n == 4 && what == "replay") {
    allow("GET");
    // replay() reads the store and rebuilds independently of this session's state.
    response.body = replay(id);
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
    response.body["model_version"] = s.learner->updates();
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
    const Eigen::MatrixXd raw = candidate_features(*task.world, {a, b}, s.feature_options, 1);
    const Eigen::VectorXd scaled_a = task.phi.row(static_cast<Eigen::Index>(task.index.at(a.id))).transpose();
    const Eigen::VectorXd scaled_b = task.phi.row(static_cast<Eigen::Index>(task.index.at(b.id))).transpose();
    const PreferenceExplanation why = explain_preference(s.learner->weights(), scaled_a, scaled_b, raw.row(0).transpose(),
                                                         raw.row(1).transpose(), feature_table(task.scene.vocabulary));
    response.body = explanation_to_json(why, a.id, b.id);
    response.body["session"] = id;
    response.body["task"] = t;
    response.body["model_version"] = s.learner->updates();
    return response;
  }
  if (n == 6 && action == "ranking") {
    allow("GET");
    response.body = {{"session", id}, {"task", t}, {"status", s.status(t)}, {"model_version", s.learner->updates()},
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
  if (action == "rerank") {
    request.allow_only({"chosen"});
    const std::string chosen = request.at("chosen").as_nonempty_string();
    require_current(t);
    task.trajectory(chosen, "chosen");
    EventRecord event = ranked_event(t, "rerank");
    event.chosen = chosen;
    if (chosen == event.top)
      throw ApiError(422, "'" + chosen + "' is already the top trajectory: choose one you prefer to it, or mark the task satisfied",
                     "chosen");
    const EventRecord stored = commit(event, {});
    response.body = {{"event", stored.seq}, {"task", t}, {"model_version", s.learner->updates()},
                     {"previous_top", stored.top}, {"ranking", ranking_json(t)}};
    return response;
  }
  if (action == "waypoint") {
    request.allow_only({"trajectory", "index", "q", "tool"});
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
                     {"model_version", s.learner->updates()},
                     {"previous_top", stored.top},
                     {"trajectory", trajectory_to_json(task.trajectory(corrected.id, "trajectory"))},
                     {"via_index", report.via_index},
                     {"ranking", ranking_json(t)}};
    return response;
  }
  if (action == "satisfied") {
    request.allow_only({"score"});
    const int score = static_cast<int>(integer_field(request.at("score"), 1, 5));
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
