#pragma once

// The parts of the server that its source files share (service.cpp: construction, restore and
// the top-level routes; session_create.cpp: new sessions, archive and deletion; session_routes.cpp:
// one session's routes; study_routes.cpp: the user-study records): the state of a session
// and of its tasks, and small helpers. Not installed.

#include "coactive/server/service.h"

#include <openssl/evp.h>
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
#include <set>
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
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/explain.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/preference_learners.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/ik.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/suite.h"

namespace coactive {
namespace server_detail {

constexpr const char* kRequest = "request";

/// One task of a session: its scene, robot, collision world and candidate set (the sampled
/// candidates first, then the corrected trajectories of effective waypoint events).
struct TaskState {
  std::string label;
  nlohmann::json scene_json;
  Scene scene;
  std::shared_ptr<const CollisionWorld> world;  ///< shared by the tasks of one scene (SharedWorlds)
  const RobotModel* robot = nullptr;            ///< the world's robot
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

/// A fresh learner of a session: one of linear_learner_names() (they learn from each feedback
/// in a step whose cost does not grow with the feedback so far, and keep a linear score).
inline std::unique_ptr<Learner> fresh_session_learner(const std::string& name, const AttributeVocabulary& vocabulary,
                                                      FeatureSet set) {
  LearnerSettings settings;
  for (const FeatureInfo& info : feature_table(vocabulary, set)) settings.feature_groups.push_back(info.group);
  return make_linear_learner(name, settings, "learner");
}

inline bool is_session_learner(const std::string& name) {
  const auto& names = linear_learner_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// Sampler settings of the server: only deterministic budgets end sampling, so a session's
/// seed always gives the same candidates.
inline SamplerOptions server_sampler(std::size_t count, std::uint64_t seed, std::size_t threads) {
  SamplerOptions sampler;
  sampler.count = count;
  sampler.seed = seed;
  sampler.threads = threads;
  sampler.time_per_trajectory = 600.0;
  sampler.time_budget = 36000.0;
  return sampler;
}

/// A model checkpoint as the store keeps it: the score's weights and the updates behind them.
inline nlohmann::json weights_json(const Learner& learner, std::size_t updates) {
  const Eigen::VectorXd w = learner.linear_weights();
  return {{"w", std::vector<double>(w.data(), w.data() + w.size())}, {"updates", updates}};
}

/// A session's starting model from its stored spec: the saved model of "initial_model" (a
/// save_model document; in sessions stored before the learner could be chosen, the weights
/// {"w", "updates"} of a TPP), else a fresh learner of "learner" (absent: tpp).
inline std::unique_ptr<Learner> stored_start_model(const nlohmann::json& spec, const std::string& id,
                                                   const std::vector<std::string>& names,
                                                   const AttributeVocabulary& vocabulary, FeatureSet set) {
  const std::string name = spec.contains("learner") ? spec.at("learner").get<std::string>() : std::string("tpp");
  if (!spec.contains("initial_model")) return fresh_session_learner(name, vocabulary, set);
  const JsonField initial(spec.at("initial_model"), id, "initial_model");
  if (initial.has("format")) {
    FeatureScaling ignored;  // the session's scaling is the spec's own
    return load_model(initial, names, ignored);
  }
  const std::vector<double> w = initial.at("w").as_number_array();
  if (w.size() != names.size()) initial.at("w").fail("expected one weight per feature");
  auto tpp = std::make_unique<TrajectoryPreferencePerceptron>(names.size());
  tpp->set_weights(Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())));
  return tpp;
}

/// SHA-256 of `text` as lowercase hex (OpenSSL's EVP digest).
inline std::string sha256_hex(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

/// Equality of two strings in a time that depends on their lengths only.
inline bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  return difference == 0;
}

/// The files a scene document names, each with its field: the robot's URDF and SRDF, the
/// MoveIt .scene file, mesh shapes.
inline std::vector<std::pair<std::string, std::string>> named_files(const nlohmann::json& scene) {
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
inline void confine_scene_files(const nlohmann::json& scene, const std::vector<std::filesystem::path>& directories,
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
inline std::size_t utf8_length(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
  return n;
}

inline const JsonField& require_object(const JsonField& body) {
  if (!body.value().is_object()) body.fail("expected a JSON object");
  return body;
}

/// A whole number in [lo, hi] read from a field (400 naming it otherwise).
inline long long integer_field(const JsonField& field, long long lo, long long hi) {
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
inline std::string relative_meshes_to_files_route(const std::string& urdf) {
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

inline std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Joins URL path segments parts[first..] with '/', refusing empty, "." and ".." segments.
inline std::string joined_file_path(const std::vector<std::string>& parts, std::size_t first) {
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
inline std::string mesh_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The bytes of a mesh file and their content type.
inline void set_file_body(const std::filesystem::path& path, std::string& raw, std::string& content_type) {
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
inline std::pair<std::string, const Shape*> scene_object_by_key(const Scene& scene, const std::string& key,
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

inline double mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Sample standard deviation (n - 1); 0 for a single value.
inline double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

inline nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

inline std::string csv_escape(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}


/// What a scene's collision world is built from: the scene as written, where it came from, the
/// package directories, and the files it reads (URDF, SRDF, meshes) with their sizes and times,
/// so an edited file gives a new world.
inline std::string world_key(const Scene& scene, const std::vector<std::filesystem::path>& package_paths) {
  // Built with append: GCC 12 warns falsely on "\n" + string here.
  std::string key = scene_to_json(scene).dump();
  key.append("\n").append(scene.source);
  for (const auto& dir : package_paths) key.append("\n").append(dir.string());
  auto stamp = [&](const std::string& path) {
    if (path.empty()) return;
    std::error_code error;
    const auto size = std::filesystem::file_size(path, error);
    const auto time = std::filesystem::last_write_time(path, error).time_since_epoch().count();
    key.append("\n").append(path).append(" ").append(std::to_string(error ? 0 : size)).append(" ");
    key.append(std::to_string(error ? 0 : time));
  };
  stamp(scene.robot.urdf_path);
  stamp(scene.robot.srdf_path);
  auto mesh_of = [&](const Shape& shape) {
    if (const auto* mesh = std::get_if<Mesh>(&shape)) stamp(mesh->resolved_path);
  };
  for (const SceneObject& object : scene.objects) mesh_of(object.shape);
  mesh_of(scene.manipulated.shape);
  return key;
}

/// The collision worlds (with their robots) of the scenes the process's sessions use, shared:
/// every session of one scene reads one world (its queries are const and take the caller's
/// scratch), instead of each holding its own robot meshes and collision objects. A world lives
/// as long as a session uses it.
class SharedWorlds {
 public:
  std::shared_ptr<const CollisionWorld> get(const Scene& scene, const std::vector<std::filesystem::path>& package_paths) {
    const std::string key = world_key(scene, package_paths);
    {
      std::lock_guard lock(mutex_);
      if (auto world = worlds_[key].lock()) return world;
    }
    // Built outside the lock (loading meshes takes a while); the first one stored wins.
    auto built = std::make_shared<const CollisionWorld>(scene, RobotModel::load(scene.robot, scene.source, package_paths));
    std::lock_guard lock(mutex_);
    if (auto world = worlds_[key].lock()) return world;
    worlds_[key] = built;
    for (auto it = worlds_.begin(); it != worlds_.end();) it = it->second.expired() ? worlds_.erase(it) : std::next(it);
    return built;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::weak_ptr<const CollisionWorld>> worlds_;
};

inline SharedWorlds& shared_worlds() {
  static SharedWorlds worlds;
  return worlds;
}

/// Loads (or shares) the robot and collision world of a task's scene.
inline void load_task_world(TaskState& task, const std::vector<std::filesystem::path>& package_paths) {
  task.world = shared_worlds().get(task.scene, package_paths);
  task.robot = &task.world->robot();
}


inline nlohmann::json event_json(const EventRecord& e) {
  return {{"seq", e.seq},     {"task", e.task},       {"kind", e.kind},       {"ranking", e.ranking},
          {"top", e.top},     {"chosen", e.chosen},   {"data", e.data},       {"created", e.created}};
}


}  // namespace server_detail

/// A session and the state derived from its event log.
struct Service::Session {
  using TaskState = server_detail::TaskState;
  SessionRecord record;
  bool deleted = false;  ///< removed while a request waited for it (under `mutex`)
  std::uint64_t last_used = 0;  ///< Service::use_clock_ when last found (under Service::mutex_)
  std::uint64_t seed = 1;
  std::size_t candidate_count = 0;
  FeatureOptions feature_options;
  FeatureSet feature_set = FeatureSet::kPaper;
  FeatureScaling scaling;
  std::vector<std::string> names;
  std::vector<std::unique_ptr<TaskState>> tasks;
  std::vector<EventRecord> events;
  /// The model at the start: a fresh learner, or the saved model the session was started from
  /// (its scaling is then the session's). Every replay learns on from a copy of it.
  std::unique_ptr<Learner> start;
  bool started_from_model = false;
  /// Corrected trajectories and their scaled features, by event index (computed once).
  std::map<std::size_t, std::pair<Trajectory, Eigen::VectorXd>> corrections;

  // Derived from the events.
  std::vector<std::size_t> effective;  ///< indices of the effective (not undone) events, in order
  std::unique_ptr<Learner> learner;
  std::size_t model_updates = 0;  ///< the learning updates applied since the start (the model version)
  std::vector<bool> satisfied;
  std::vector<int> self_scores;
  std::vector<int> reranks, waypoints;
  std::vector<int> neither;  ///< per task: "about equal" answers (no update)
  std::vector<double> presented;  ///< when each task's clock started: its first display, else when it became current (0: not yet)
  std::vector<bool> shown;        ///< the task was displayed (a "shown" event) since it became current
  std::size_t current = 0;        ///< tasks.size() when every task is satisfied
  std::size_t waypoint_events = 0;

  /// What the list of sessions shows of the session when it is not in memory, kept with every
  /// event as its data "after".
  nlohmann::json state_after() const {
    return {{"events", events.size()}, {"current_task", current}, {"model_version", model_updates}};
  }
  std::mutex mutex;

  TaskState& task(std::size_t t) { return *tasks[t]; }

  CandidateSet candidate_set(std::size_t t) const {
    const TaskState& task = *tasks[t];
    return CandidateSet{task.label, task.phi, &task.trajectories, &task.scene, task.world.get()};
  }
  Eigen::VectorXd scores(std::size_t t) const { return learner->score(candidate_set(t)); }
  /// The order the candidates are shown in: by score, or for a learner that chooses its
  /// questions the best-scored first and then by what their comparison with it tells.
  std::vector<std::size_t> order(std::size_t t) const { return learner->presentation(candidate_set(t), seed); }
  /// The session's features (unscaled) of trajectories of task `task`.
  Eigen::MatrixXd raw_features(const TaskState& task, const std::vector<Trajectory>& trajectories, std::size_t threads) const {
    return extend_features(candidate_features(*task.world, trajectories, feature_options, threads), task.scene,
                           trajectories, feature_set);
  }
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
    const Eigen::MatrixXd raw = raw_features(t, parsed, 1);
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
      ++model_updates;
    } else if (e.kind == "neither") {
      ++neither[t];  // the user sees no better candidate and is not satisfied: nothing to learn
    } else if (e.kind == "satisfied") {
      satisfied[t] = true;
      self_scores[t] = e.data.at("score").get<int>();
      current = t + 1;
      if (current < tasks.size()) {
        presented[current] = e.created;
        shown[current] = false;
      }
    } else if (e.kind == "shown" && t == current && !shown[t]) {
      presented[t] = e.created;  // the participant's time counts from the first display
      shown[t] = true;
    }
  }

  /// The position in `effective` of the event an undo cancels: the latest that is not a
  /// "shown" record (a display is not feedback), or none.
  std::optional<std::size_t> undoable() const {
    for (std::size_t k = effective.size(); k-- > 0;)
      if (events[effective[k]].kind != "shown") return k;
    return std::nullopt;
  }

  /// Applies the log's last event to the derived state, as replay_all would have: an undo
  /// replays the log, any other event is applied after the effective ones.
  void apply_last() {
    const std::size_t index = events.size() - 1;
    if (events[index].kind == "undo") return replay_all();
    effective.push_back(index);
    if (events[index].kind == "waypoint") ++waypoint_events;
    apply(index);
  }

  /// Recomputes every derived field from the event log: undo events cancel the latest
  /// effective event, then the effective events are applied in order from the initial state.
  void replay_all() {
    effective.clear();
    waypoint_events = 0;
    for (std::size_t i = 0; i < events.size(); ++i) {
      if (events[i].kind == "undo") {
        if (const auto k = undoable()) effective.erase(effective.begin() + static_cast<std::ptrdiff_t>(*k));
      } else {
        effective.push_back(i);
      }
      if (events[i].kind == "waypoint") ++waypoint_events;
    }
    learner = start->clone();
    model_updates = 0;
    satisfied.assign(tasks.size(), false);
    self_scores.assign(tasks.size(), 0);
    reranks.assign(tasks.size(), 0);
    neither.assign(tasks.size(), 0);
    waypoints.assign(tasks.size(), 0);
    presented.assign(tasks.size(), 0.0);
    shown.assign(tasks.size(), false);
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

}  // namespace coactive
