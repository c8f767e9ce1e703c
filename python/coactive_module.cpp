// The Python module `coactive` (docs/python.md): scenes and robots, task checks, sampling,
// features as NumPy arrays, every learner, ranking and nDCG, datasets and the evaluation.
// Bad input raises coactive.InputError with the library's message.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/json_input.h"
#include "coactive/core/scene.h"
#include "coactive/eval/dataset.h"
#include "coactive/eval/evaluation.h"
#include "coactive/eval/feature_arrays.h"
#include "coactive/eval/linear_user.h"
#include "coactive/eval/rule_user.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"
#include "coactive/learning/baselines.h"
#include "coactive/learning/factory.h"
#include "coactive/learning/forest_ranking.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/scaling.h"
#include "coactive/learning/svm_rank.h"
#include "coactive/planning/ros_formats.h"
#include "coactive/planning/sampler.h"
#include "coactive/planning/time_parameterization.h"
#include "coactive/planning/trajectory.h"
#include "coactive/robot/robot_model.h"
#include "coactive/suites/expert.h"
#include "coactive/suites/expert_user.h"

namespace py = pybind11;
using namespace coactive;

namespace {

/// A waypoint vector (velocities or accelerations) of every waypoint, one row each; None for a
/// set read without them (written before candidates carried them).
py::object waypoint_rows(const Trajectory& t, Eigen::VectorXd Waypoint::*field) {
  const auto n = static_cast<Eigen::Index>(t.waypoints.size());
  const Eigen::Index dof = n ? t.waypoints.front().q.size() : 0;
  Eigen::MatrixXd out(n, dof);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd& v = t.waypoints[static_cast<std::size_t>(i)].*field;
    if (v.size() != dof) return py::none();
    out.row(i) = v.transpose();
  }
  return py::cast(out);
}

/// nlohmann JSON to Python objects and back, through the json module (exact for the JSON
/// the library writes).
py::object to_python(const nlohmann::json& value) { return py::module_::import("json").attr("loads")(value.dump()); }
/// What json.dumps cannot write as JSON (NaN, infinity, an object that is no JSON value) is
/// bad input, as in a file.
nlohmann::json from_python(const py::handle& value) {
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(value, py::arg("allow_nan") = false).cast<std::string>();
  } catch (const py::error_already_set& error) {
    if (!error.matches(PyExc_ValueError) && !error.matches(PyExc_TypeError)) throw;
    throw InputError("", "", "not a JSON value: " + py::str(error.value()).cast<std::string>());
  }
  return nlohmann::json::parse(text);
}

/// A scene with its robot and collision world, built once: what sampling, checks and features
/// run in. Owns everything it refers to.
struct World {
  std::shared_ptr<const CollisionWorld> world;
  explicit World(const Scene& scene, const std::vector<std::filesystem::path>& package_paths) {
    const RobotModel robot = RobotModel::load(scene.robot, scene.source, package_paths);
    world = std::make_shared<const CollisionWorld>(scene, robot);
  }
};

/// Trajectories given to a world must be of its robot: every waypoint one value per chain joint
/// (those of another world's robot would be featurised against the wrong arm).
void check_trajectories(const World& w, const std::vector<Trajectory>& trajectories) {
  const auto dof = static_cast<Eigen::Index>(w.world->robot().dof());
  for (std::size_t i = 0; i < trajectories.size(); ++i)
    for (const Waypoint& waypoint : trajectories[i].waypoints)
      if (waypoint.q.size() != dof)
        throw InputError("", "trajectories[" + std::to_string(i) + "]",
                         "has waypoints of " + std::to_string(waypoint.q.size()) + " joints, the world's robot " +
                             std::to_string(dof) + " (a trajectory of another world?)");
}

/// A learner with the feature layout it was made for.
struct PyLearner {
  std::shared_ptr<Learner> learner;
  Eigen::Index dimensions = 0;
  void check(const Eigen::MatrixXd& phi, const char* what) const {
    if (phi.cols() != dimensions)
      throw InputError("", what, "expected " + std::to_string(dimensions) + " feature columns, got " + std::to_string(phi.cols()));
    if (!phi.allFinite()) throw InputError("", what, "every feature value must be a finite number");
  }
  /// The geometric rankers need the trajectories (and the manual one the world) besides phi.
  void check_geometry(const Eigen::MatrixXd& phi, const std::optional<std::vector<Trajectory>>& trajectories,
                      const World* world) const {
    if (trajectories && world) check_trajectories(*world, *trajectories);
    const bool geometry = learner->name() == "manual" || learner->name() == "geometric";
    if (geometry && !trajectories)
      throw InputError("", "trajectories", learner->name() + " ranks from geometry: give the trajectories (and the world)");
    if (learner->name() == "manual" && !world) throw InputError("", "world", "manual ranks from the scene: give the world");
    if (trajectories && static_cast<Eigen::Index>(trajectories->size()) != phi.rows())
      throw InputError("", "trajectories", "expected one trajectory per row of phi");
  }
};

CandidateSet candidate_set(const Eigen::MatrixXd& phi, const std::vector<Trajectory>* trajectories, const World* world) {
  CandidateSet set{"python", phi};
  if (trajectories) set.trajectories = trajectories;
  if (world) {
    set.scene = &world->world->scene();
    set.world = world->world.get();
  }
  return set;
}

py::dict result_dict(const EvalResult& r) {
  py::dict out;
  out["ndcg1"] = r.ndcg1;
  out["ndcg3"] = r.ndcg3;
  out["initial_ndcg1"] = r.initial_ndcg1;
  out["initial_ndcg3"] = r.initial_ndcg3;
  out["mean_ndcg1"] = r.mean_ndcg1;
  out["mean_ndcg3"] = r.mean_ndcg3;
  out["mean_ndcg1_std"] = r.mean_ndcg1_std;
  out["chance_ndcg1"] = r.chance_ndcg1;
  out["chance_ndcg3"] = r.chance_ndcg3;
  out["regret"] = r.regret;
  out["feedbacks"] = r.feedbacks;
  out["rounds"] = r.rounds;
  out["tasks"] = r.tasks;
  py::dict categories;
  for (const auto& [category, means] : r.by_category) categories[py::str(category)] = py::make_tuple(means.first, means.second);
  out["by_category"] = categories;
  out["sequences"] = r.sequences;
  out["sequences_reaching_target"] = r.sequences_reaching_target;
  out["feedbacks_to_target_sum"] = r.feedbacks_to_target_sum;
  return out;
}

/// A user by name, as the CLI's --user: expert, h1 .. g5, linear, rules-N.
std::unique_ptr<UserModel> named_user(const std::string& name, const Dataset& dataset) {
  if (name == "linear") return std::make_unique<LinearUser>(dataset);
  if (const auto seed = rule_user_seed(name, "user")) return std::make_unique<RuleUser>(dataset, *seed);
  return std::make_unique<ExpertUser>(name, builtin_user(name, "user"));
}

// The bindings, one function per area of the library.

void bind_scenes_and_trajectories(py::module_& m) {
  // Scenes.
  py::class_<Scene>(m, "Scene", "A task context: robot, objects, the held object and its goal")
      .def_readonly("name", &Scene::name)
      .def_readonly("description", &Scene::description)
      .def_readonly("source", &Scene::source)
      .def_property_readonly("objects",
                             [](const Scene& s) {
                               py::list out;
                               for (const SceneObject& o : s.objects) {
                                 py::dict d;
                                 d["name"] = o.name;
                                 d["attributes"] = s.vocabulary.names_of(o.attributes);
                                 d["surface"] = o.surface;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("held_attributes", [](const Scene& s) { return s.vocabulary.names_of(s.manipulated.attributes); })
      .def_property_readonly("attribute_vocabulary", [](const Scene& s) { return s.vocabulary.names(); })
      .def("to_json", [](const Scene& s) { return to_python(scene_to_json(s)); }, "The scene in the file format, as a dict")
      .def("__repr__", [](const Scene& s) { return "<coactive.Scene '" + s.name + "'>"; });
  m.def("builtin_scene_names", &builtin_scene_names, "Names of the scenes compiled into the library");
  m.def("builtin_scene", &builtin_scene, py::arg("name"), "A built-in scene by name");
  m.def("read_scene", [](const std::string& spec) { return read_scene(spec); }, py::arg("spec"),
        "A built-in scene name, or a scene file (docs/scene-format.md)");
  m.def("parse_scene",
        [](const py::dict& document, const std::string& source, const std::filesystem::path& directory) {
          return parse_scene(from_python(document), source, directory);
        },
        py::arg("document"), py::arg("source") = "<python>", py::arg("directory") = std::filesystem::path("."),
        "A scene from a dict in the file format; relative paths resolve against `directory`");

  // Trajectories.
  py::class_<Trajectory>(m, "Trajectory", "A candidate trajectory: waypoints with joint values and time stamps")
      .def_readonly("id", &Trajectory::id)
      .def_readonly("duration", &Trajectory::duration)
      .def_readonly("method", &Trajectory::method)
      .def_readonly("joint_length", &Trajectory::joint_length)
      .def_readonly("object_length", &Trajectory::object_length)
      .def_property_readonly("times",
                             [](const Trajectory& t) {
                               Eigen::VectorXd out(static_cast<Eigen::Index>(t.waypoints.size()));
                               for (std::size_t i = 0; i < t.waypoints.size(); ++i) out[static_cast<Eigen::Index>(i)] = t.waypoints[i].t;
                               return out;
                             })
      .def_property_readonly("positions",
                             [](const Trajectory& t) {
                               const Eigen::Index n = static_cast<Eigen::Index>(t.waypoints.size());
                               Eigen::MatrixXd out(n, n ? t.waypoints.front().q.size() : 0);
                               for (Eigen::Index i = 0; i < n; ++i) out.row(i) = t.waypoints[static_cast<std::size_t>(i)].q.transpose();
                               return out;
                             },
                             "Joint values, one row per waypoint")
      .def_property_readonly("velocities",
                             [](const Trajectory& t) { return waypoint_rows(t, &Waypoint::qd); },
                             "Joint velocities at the waypoints (the timed path's), one row per waypoint; None when not known")
      .def_property_readonly("accelerations",
                             [](const Trajectory& t) { return waypoint_rows(t, &Waypoint::qdd); },
                             "Joint accelerations at the waypoints, one row per waypoint; None when not known")
      .def_property_readonly("object_positions",
                             [](const Trajectory& t) {
                               Eigen::MatrixXd out(static_cast<Eigen::Index>(t.waypoints.size()), 3);
                               for (std::size_t i = 0; i < t.waypoints.size(); ++i)
                                 out.row(static_cast<Eigen::Index>(i)) = t.waypoints[i].object.translation().transpose();
                               return out;
                             },
                             "The held object's positions (m, world frame), one row per waypoint")
      .def("to_json", [](const Trajectory& t) { return to_python(trajectory_to_json(t)); })
      .def("__repr__", [](const Trajectory& t) { return "<coactive.Trajectory '" + t.id + "'>"; });
}

py::class_<World> bind_world(py::module_& m) {
  // The world: scene, robot, collision.
  py::class_<World> world(m, "World", "A scene with its robot (from its URDF) and collision world");
  world
      .def(py::init<const Scene&, const std::vector<std::filesystem::path>&>(), py::arg("scene"),
           py::arg("package_paths") = std::vector<std::filesystem::path>{})
      .def_property_readonly("scene", [](const World& w) { return w.world->scene(); })
      .def_property_readonly("robot_name", [](const World& w) { return w.world->robot().name(); })
      .def_property_readonly("joint_names", [](const World& w) { return w.world->robot().joint_names(); })
      .def_property_readonly("dof", [](const World& w) { return w.world->robot().dof(); })
      .def("start", [](const World& w) { return start_configuration(w.world->scene(), w.world->robot()); },
           "The start configuration")
      .def("tool_pose",
           [](const World& w, const Eigen::VectorXd& q) {
             if (q.size() != static_cast<Eigen::Index>(w.world->robot().dof()))
               throw InputError("", "q", "expected " + std::to_string(w.world->robot().dof()) + " joint values");
             return w.world->robot().tool_pose(q).matrix();
           },
           py::arg("q"), "The tool frame at q, a 4x4 matrix")
      .def("is_valid",
           [](const World& w, const Eigen::VectorXd& q) {
             if (q.size() != static_cast<Eigen::Index>(w.world->robot().dof()))
               throw InputError("", "q", "expected " + std::to_string(w.world->robot().dof()) + " joint values");
             CollisionWorkspace workspace = w.world->make_workspace();
             return w.world->is_valid(q, workspace);
           },
           py::arg("q"), "Within limits and free of collision")
      .def("check_task",
           [](const World& w) {
             const TaskCheck check = coactive::check_task(*w.world);
             py::dict out;
             out["start"] = check.start;
             out["start_clearance"] = check.start_clearance;
             out["goal_reachable"] = check.goal.success;
             out["goal"] = check.goal.q;
             out["goal_reason"] = check.goal.reason;
             out["goal_arm_clearance"] = check.goal_arm_clearance;
             return out;
           },
           "Whether the task can be done: the start's clearance, the goal's IK");
  return world;
}

/// What runs in a world: sampling, features, timing, trajectory sets, the simulated expert.
void bind_world_planning(py::class_<World>& world) {
  world
      .def("sample",
           [](const World& w, std::size_t count, std::uint64_t seed, std::size_t waypoints, std::size_t threads,
              const std::string& planner, double time_budget) {
             SamplerOptions options;
             options.count = count;
             options.seed = seed;
             options.waypoints = waypoints;
             options.threads = threads;
             options.planner = planner;
             options.time_budget = time_budget;
             SampleReport report;
             {
               py::gil_scoped_release release;
               report = sample_trajectories(*w.world, start_configuration(w.world->scene(), w.world->robot()), options);
             }
             if (report.trajectories.empty()) throw InputError("", "sample", sample_status_name(report.status) + std::string(": ") + report.message);
             return report.trajectories;
           },
           py::arg("count") = 20, py::arg("seed") = 1, py::arg("waypoints") = 50, py::arg("threads") = 0,
           py::arg("planner") = "rrtconnect", py::arg("time_budget") = 30.0,
           "Diverse collision-free candidate trajectories (docs/planning.md); the same seed gives the same set")
      .def("features",
           [](const World& w, const std::vector<Trajectory>& trajectories, const std::string& set) {
             check_trajectories(w, trajectories);
             const FeatureSet features = parse_feature_set(set, "set");
             Eigen::MatrixXd raw;
             {
               py::gil_scoped_release release;
               raw = candidate_features(*w.world, trajectories, FeatureOptions{}, 0);
             }
             return extend_features(raw, w.world->scene(), trajectories, features);
           },
           py::arg("trajectories"), py::arg("set") = "paper",
           "phi of every trajectory, one row each (docs/features.md): the paper's set or task-conditioned")
      .def("feature_names",
           [](const World& w, const std::string& set) {
             std::vector<std::string> names;
             for (const FeatureInfo& f : feature_table(w.world->scene().vocabulary, parse_feature_set(set, "set"))) names.push_back(f.name);
             return names;
           },
           py::arg("set") = "paper")
      .def("feature_groups",
           [](const World& w, const std::string& set) {
             std::vector<std::string> groups;
             for (const FeatureInfo& f : feature_table(w.world->scene().vocabulary, parse_feature_set(set, "set"))) groups.push_back(f.group);
             return groups;
           },
           py::arg("set") = "paper")
      .def("read_trajectories", [](const World& w, const py::dict& document) {
             return trajectories_from_json(JsonField(from_python(document), "<python>"), *w.world);
           },
           py::arg("document"), "Trajectories from a trajectory-set dict (docs/planning.md); frames recomputed")
      .def("trajectory_set",
           [](const World& w, const std::vector<Trajectory>& trajectories) {
             check_trajectories(w, trajectories);
             return to_python(trajectory_set_to_json(w.world->scene().name, w.world->robot(), trajectories, nlohmann::json::object()));
           },
           py::arg("trajectories"), "A trajectory-set document (dict) of these trajectories")
      .def("time_parameterize",
           [](const World& w, const Trajectory& trajectory, double acceleration, double joint_speed, double velocity_scale,
              double acceleration_scale, double sample_period) {
             TimeParameterizationOptions options;
             options.acceleration = acceleration;
             options.joint_speed = joint_speed;
             options.velocity_scale = velocity_scale;
             options.acceleration_scale = acceleration_scale;
             options.sample_period = sample_period;
             const TimedTrajectory timed = coactive::time_parameterize(trajectory, w.world->robot(), options);
             const auto n = static_cast<Eigen::Index>(timed.samples.size());
             const auto dof = static_cast<Eigen::Index>(w.world->robot().dof());
             Eigen::VectorXd t(n);
             Eigen::MatrixXd q(n, dof), qd(n, dof), qdd(n, dof);
             for (Eigen::Index k = 0; k < n; ++k) {
               const TimedSample& s = timed.samples[static_cast<std::size_t>(k)];
               t[k] = s.t;
               q.row(k) = s.position.transpose();
               qd.row(k) = s.velocity.transpose();
               qdd.row(k) = s.acceleration.transpose();
             }
             py::dict out;
             out["t"] = t;
             out["positions"] = q;
             out["velocities"] = qd;
             out["accelerations"] = qdd;
             out["duration"] = timed.duration;
             out["max_tool_deviation"] = timed.max_tool_deviation;
             out["joint_trajectory"] = to_python(joint_trajectory_to_json(w.world->robot().joint_names(), timed));
             return out;
           },
           py::arg("trajectory"), py::arg("acceleration") = 1.5, py::arg("joint_speed") = 0.5, py::arg("velocity_scale") = 1.0,
           py::arg("acceleration_scale") = 1.0, py::arg("sample_period") = 0.01,
           "The trajectory timed within the joint limits, rest to rest (docs/planning.md): t, positions, velocities, "
           "accelerations, and the ROS 2 JointTrajectory message as a dict")
      .def("expert_scores",
           [](const World& w, const std::vector<Trajectory>& trajectories, const std::string& user) {
             check_trajectories(w, trajectories);
             const SimulatedExpert expert(builtin_user(user, "user"));
             return expert.scores(w.world->scene(), *w.world, trajectories);
           },
           py::arg("trajectories"), py::arg("user") = "expert",
           "A simulated user's noiseless utilities (1..5) of a candidate set (docs/expert.md)");

}

/// Labelled candidate sets [(phi, labels), ...] from Python, checked.
std::vector<LabelledSet> labelled_sets(const std::vector<std::pair<Eigen::MatrixXd, std::vector<double>>>& training) {
  if (training.empty()) throw InputError("", "training", "give at least one labelled candidate set");
  std::vector<LabelledSet> sets;
  for (std::size_t i = 0; i < training.size(); ++i) {
    const auto& [phi, labels] = training[i];
    const std::string field = "training[" + std::to_string(i) + "]";
    if (phi.rows() < 2) throw InputError("", field, "a candidate set needs at least two candidates to rank");
    if (phi.cols() < 1) throw InputError("", field, "a candidate set needs at least one feature");
    if (static_cast<std::size_t>(phi.rows()) != labels.size()) throw InputError("", field, "give one label per row of phi");
    if (phi.cols() != training.front().first.cols()) throw InputError("", field, "the sets have different feature counts");
    if (!phi.allFinite()) throw InputError("", field, "every feature value must be a finite number");
    for (const double label : labels)
      if (!std::isfinite(label)) throw InputError("", field, "every label must be a finite number");
    sets.push_back({phi, labels});
  }
  return sets;
}

void bind_learning(py::module_& m) {
  // Feature scaling.
  py::class_<FeatureScaling>(m, "FeatureScaling", "Per-dimension standardisation of features, saved with every model")
      .def_static("fit",
                  [](const Eigen::MatrixXd& features, std::vector<std::string> names) {
                    if (features.rows() < 1) throw InputError("", "features", "give at least one row of features");
                    if (static_cast<std::size_t>(features.cols()) != names.size())
                      throw InputError("", "names", "expected one name per feature column (" + std::to_string(features.cols()) +
                                                        "), got " + std::to_string(names.size()));
                    if (!features.allFinite()) throw InputError("", "features", "every feature value must be a finite number");
                    return FeatureScaling::fit(features, std::move(names));
                  },
                  py::arg("features"), py::arg("names"))
      .def("apply",
           [](const FeatureScaling& s, const Eigen::MatrixXd& features) {
             if (features.cols() != s.offset.size())
               throw InputError("", "features", "expected " + std::to_string(s.offset.size()) + " feature columns, got " +
                                                    std::to_string(features.cols()));
             if (!features.allFinite()) throw InputError("", "features", "every feature value must be a finite number");
             return s.apply_rows(features);
           },
           py::arg("features"))
      .def_readonly("names", &FeatureScaling::names)
      .def_readonly("bound", &FeatureScaling::bound)
      .def("to_json", [](const FeatureScaling& s) { return to_python(s.to_json()); });

  // Learners.
  py::class_<PyLearner>(m, "Learner", "A ranking of candidates by score, learning from coactive feedback")
      .def_property_readonly("name", [](const PyLearner& l) { return l.learner->name(); })
      .def_property_readonly("dimensions", [](const PyLearner& l) { return l.dimensions; })
      .def("score",
           [](const PyLearner& l, const Eigen::MatrixXd& phi, const std::optional<std::vector<Trajectory>>& trajectories,
              const World* world) {
             l.check(phi, "phi");
             l.check_geometry(phi, trajectories, world);
             return l.learner->score(candidate_set(phi, trajectories ? &*trajectories : nullptr, world));
           },
           py::arg("phi"), py::arg("trajectories") = std::nullopt, py::arg("world") = nullptr,
           "Scores of the candidates (rows of phi, scaled), higher is better")
      .def("presentation",
           [](const PyLearner& l, const Eigen::MatrixXd& phi, std::uint64_t seed,
              const std::optional<std::vector<Trajectory>>& trajectories, const World* world) {
             l.check(phi, "phi");
             l.check_geometry(phi, trajectories, world);
             return l.learner->presentation(candidate_set(phi, trajectories ? &*trajectories : nullptr, world), seed);
           },
           py::arg("phi"), py::arg("seed") = 0, py::arg("trajectories") = std::nullopt, py::arg("world") = nullptr,
           "The order shown to the user, the robot's proposal first")
      .def("update",
           [](PyLearner& l, const Eigen::VectorXd& phi_top, const Eigen::VectorXd& phi_feedback, const std::string& kind,
              std::optional<Eigen::MatrixXd> candidates, const std::string& context) {
             for (const auto& [vector, name] : {std::pair{&phi_top, "phi_top"}, std::pair{&phi_feedback, "phi_feedback"}}) {
               if (vector->size() != l.dimensions)
                 throw InputError("", name, "expected " + std::to_string(l.dimensions) + " feature values");
               if (!vector->allFinite()) throw InputError("", name, "every feature value must be a finite number");
             }
             FeedbackEvent event{context, phi_top, phi_feedback, kind, nullptr};
             if (candidates) {
               l.check(*candidates, "candidates");
               event.candidates = std::make_shared<const Eigen::MatrixXd>(*candidates);
             }
             l.learner->update(event);
           },
           py::arg("phi_top"), py::arg("phi_feedback"), py::arg("kind") = "click-one-to-replace-top",
           py::arg("candidates") = std::nullopt, py::arg("context") = "python",
           "Learns from one piece of feedback: the user prefers phi_feedback to the presented top phi_top")
      .def("parameters", [](const PyLearner& l) { return to_python(l.learner->parameters()); })
      .def("clone", [](const PyLearner& l) { return PyLearner{std::shared_ptr<Learner>(l.learner->clone()), l.dimensions}; })
      .def("__repr__", [](const PyLearner& l) { return "<coactive.Learner '" + l.learner->name() + "'>"; });
  m.def("learner_names", [] {
    std::vector<std::string> names = feedback_learner_names();
    names.insert(names.end(), {"oracle-svm", "oracle-forest", "manual", "geometric"});
    return names;
  });
  m.def("make_learner",
        [](const std::string& name, const std::vector<std::string>& feature_groups, double mmp_c) {
          if (trained_on_labels(name))
            throw InputError("", "name", name + " is trained on labels: use coactive.train_" + (name == "oracle-svm" ? "oracle_svm" : "oracle_forest"));
          if (feature_groups.empty()) throw InputError("", "feature_groups", "give one group name per feature");
          if (!(mmp_c > 0.0) || !std::isfinite(mmp_c)) throw InputError("", "mmp_c", "must be a positive number");
          return PyLearner{std::shared_ptr<Learner>(make_learner(name, LearnerSettings{mmp_c, feature_groups}, "name")),
                           static_cast<Eigen::Index>(feature_groups.size())};
        },
        py::arg("name"), py::arg("feature_groups"), py::arg("mmp_c") = 1.0,
        "A fresh learner: tpp, tpp-averaged, bayes, bayes-blocks, bayes-active, bayes-kernel, mmp-online, manual or "
        "geometric; "
        "one feature group name per feature (World.feature_groups())");
  m.def("train_oracle_svm",
        [](const std::vector<std::pair<Eigen::MatrixXd, std::vector<double>>>& training, double c) {
          if (!(c > 0.0) || !std::isfinite(c)) throw InputError("", "c", "must be a positive number");
          const std::vector<LabelledSet> sets = labelled_sets(training);
          py::gil_scoped_release unlocked;  // training touches no Python object
          return PyLearner{std::make_shared<OracleSvm>(sets, c), training.front().first.cols()};
        },
        py::arg("training"), py::arg("c") = 1.0, "Oracle-svm (SVM-rank) on labelled sets [(phi, labels), ...]");
  m.def("train_oracle_forest",
        [](const std::vector<std::pair<Eigen::MatrixXd, std::vector<double>>>& training) {
          const std::vector<LabelledSet> sets = labelled_sets(training);
          py::gil_scoped_release unlocked;  // training touches no Python object
          return PyLearner{std::make_shared<OracleForest>(sets), training.front().first.cols()};
        },
        py::arg("training"),
        "Oracle-forest (a random forest over phi, of each label minus its set's mean) on labelled sets [(phi, labels), ...]");
  m.def("save_model",
        [](const PyLearner& l, const FeatureScaling& scaling) {
          if (static_cast<Eigen::Index>(scaling.names.size()) != l.dimensions)
            throw InputError("", "scaling", "the scaling has " + std::to_string(scaling.names.size()) + " features, the learner " +
                                                std::to_string(l.dimensions));
          return to_python(save_model(*l.learner, scaling));
        },
        py::arg("learner"), py::arg("scaling"), "A model file's document (dict)");
  m.def("load_model",
        [](const py::dict& model, const std::vector<std::string>& feature_names) {
          FeatureScaling scaling;
          std::unique_ptr<Learner> learner = load_any_model(JsonField(from_python(model), "model"), feature_names, scaling);
          return py::make_tuple(PyLearner{std::shared_ptr<Learner>(std::move(learner)), static_cast<Eigen::Index>(feature_names.size())},
                                scaling);
        },
        py::arg("model"), py::arg("feature_names"), "(learner, scaling) from a model document");

}

void bind_ranking_datasets_and_evaluation(py::module_& m) {
  // Ranking and metrics.
  m.def("rank_by_score", &rank_by_score, py::arg("scores"), py::arg("tie_seed") = 0,
        "Indices by decreasing score, ties broken by a seeded rule");
  m.def("ndcg_at_k",
        [](const std::vector<std::size_t>& order, const std::vector<double>& labels, std::size_t k) {
          if (order.size() != labels.size()) throw InputError("", "order", "expected one index per label");
          std::vector<bool> seen(labels.size(), false);
          for (const std::size_t i : order) {
            if (i >= labels.size()) throw InputError("", "order", "index " + std::to_string(i) + " is out of range");
            if (seen[i]) throw InputError("", "order", "index " + std::to_string(i) + " is given twice (expected a ranking of every candidate)");
            seen[i] = true;
          }
          if (k == 0) throw InputError("", "k", "must be at least 1");
          for (const double label : labels)
            if (!std::isfinite(label)) throw InputError("", "labels", "every label must be a finite number");
          return ndcg_at_k(order, labels, k);
        },
        py::arg("order"), py::arg("labels"), py::arg("k"));
  m.def("expected_random_ndcg",
        [](const std::vector<double>& labels, std::size_t k) {
          if (k == 0) throw InputError("", "k", "must be at least 1");
          for (const double label : labels)
            if (!std::isfinite(label)) throw InputError("", "labels", "every label must be a finite number");
          return expected_random_ndcg(labels, k);
        },
        py::arg("labels"), py::arg("k"), "The chance level of nDCG@k");

  // Datasets and the evaluation.
  py::class_<Scenario>(m, "Scenario")
      .def_readonly("id", &Scenario::id)
      .def_readonly("role", &Scenario::role)
      .def_readonly("split", &Scenario::split)
      .def_readonly("scene", &Scenario::scene)
      .def_readonly("trajectories", &Scenario::trajectories)
      .def_readonly("labels", &Scenario::labels)
      .def_readonly("raw_features", &Scenario::raw_features, "The paper's phi, unscaled (after featurize)");
  py::class_<Task>(m, "Task")
      .def_readonly("id", &Task::id)
      .def_readonly("category", &Task::category)
      .def_readonly("scenarios", &Task::scenarios);
  py::class_<Dataset, std::shared_ptr<Dataset>>(m, "Dataset", "A labelled benchmark suite (docs/protocol.md)")
      .def_readonly("name", &Dataset::name)
      .def_readonly("tasks", &Dataset::tasks)
      .def_property_readonly("directory", [](const Dataset& d) { return d.directory; });
  m.def("read_dataset",
        [](const std::filesystem::path& directory, bool featurize) {
          auto dataset = std::make_shared<Dataset>(read_dataset(directory));
          if (featurize) {
            py::gil_scoped_release release;
            featurize_dataset_cached(*dataset);
          }
          return dataset;
        },
        py::arg("directory"), py::arg("featurize") = true,
        "Reads DIR/suite.json and what it names; with featurize, fills every scenario's raw_features "
        "(from DIR/features.npy when it holds)");
  m.def("evaluate",
        [](const Dataset& dataset, const std::string& learner, const std::string& protocol, const std::string& setting,
           const std::string& feedback, std::size_t iterations, std::uint64_t seed, std::size_t seeds, bool shuffle_labels,
           const std::string& features, const std::string& user, std::size_t threads) {
          for (const Task& task : dataset.tasks)
            for (const Scenario& s : task.scenarios)
              if (s.raw_features.rows() != static_cast<Eigen::Index>(s.trajectories.size()))
                throw InputError(dataset.directory.string(), "dataset", "read it with featurize=True first");
          EvalOptions options;
          options.learner = learner;
          options.protocol = protocol;
          options.setting = setting;
          options.feedback = parse_feedback_model(feedback, "feedback");
          options.iterations = iterations;
          options.seed = seed;
          options.seeds = seeds;
          options.shuffle_labels = shuffle_labels;
          options.features = parse_feature_set(features, "features");
          options.threads = threads;
          std::unique_ptr<UserModel> judge;
          if (!user.empty()) judge = named_user(user, dataset);
          options.user = judge.get();
          EvalResult result;
          {
            py::gil_scoped_release release;
            result = run_evaluation(dataset, options);
          }
          return result_dict(result);
        },
        py::arg("dataset"), py::arg("learner") = "tpp", py::arg("protocol") = "online", py::arg("setting") = "untrained",
        py::arg("feedback") = "click-one-to-replace-top", py::arg("iterations") = 20, py::arg("seed") = 1, py::arg("seeds") = 1,
        py::arg("shuffle_labels") = false, py::arg("features") = "paper", py::arg("user") = "", py::arg("threads") = 0,
        "The coactive-loop evaluation (docs/protocol.md), as `coactive eval`: nDCG curves, t = 0, chance level");
}

}  // namespace

PYBIND11_MODULE(coactive, m) {
  m.doc() = "coactive: learning preferences for manipulation from coactive feedback";
  m.attr("__version__") = "0.1.0";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    }
  });

  bind_scenes_and_trajectories(m);
  py::class_<World> world = bind_world(m);
  bind_world_planning(world);
  bind_learning(m);
  bind_ranking_datasets_and_evaluation(m);
}
