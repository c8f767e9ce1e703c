#include "coactive/suites/expert.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <variant>

#include "coactive/collision/geometry.h"
#include "coactive/core/error.h"

namespace coactive {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kDegree = std::numbers::pi / 180.0;

constexpr std::array<PreferenceInfo, kPreferenceCount> kPreferenceInfo{{
    {"upright", "rad", true},
    {"fragile_lift", "m", true},
    {"fragile_speed", "m/s", true},
    {"fragile_acceleration", "m/s^2", true},
    {"heavy_over_fragile", "fraction", true},
    {"liquid_over_electronics", "fraction", true},
    {"liquid_near_electronics", "m", false},
    {"spill_over_electronics", "rad", true},
    {"sharp_near_human", "m", false},
    {"sharp_pointing", "|cos|", true},
    {"hot_near_human", "m", false},
    {"over_human", "fraction", true},
    {"jerk", "m/s^3", true},
    {"joint_limits", "fraction of range", false},
    {"elbow_raise", "m", true},
    {"wrist_bend", "rad", true},
    {"grazing", "m", false},
    {"detour", "ratio - 1", true},
    {"ups_and_downs", "count", true},
}};

std::size_t at_index(Preference p) { return static_cast<std::size_t>(p); }

bool has_attribute(const Scene& scene, AttributeMask mask, const char* attribute) {
  const auto index = scene.vocabulary.index_of(attribute);
  return index && (mask & (AttributeMask{1} << *index));
}

std::string lower_case(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

/// Flowers stand upright too; no attribute says "flower", so the name does.
bool is_flower(const std::string& name) {
  const std::string n = lower_case(name);
  return n.find("flower") != std::string::npos || n.find("vase") != std::string::npos;
}

/// The direction of a sharp object's blade in its own frame: the longest edge of a box, the
/// axis of a cylinder; none for spheres and meshes.
std::optional<Eigen::Vector3d> blade_axis(const Shape& shape) {
  if (const auto* box = std::get_if<Box>(&shape)) {
    Eigen::Index longest = 0;
    box->size.maxCoeff(&longest);
    return Eigen::Vector3d::Unit(longest);
  }
  if (std::holds_alternative<Cylinder>(shape)) return Eigen::Vector3d::UnitZ();
  return std::nullopt;
}

/// Held object position at time `time` by linear interpolation of the waypoints in time.
Eigen::Vector3d position_at(const Trajectory& trajectory, double time) {
  const auto& w = trajectory.waypoints;
  if (time <= w.front().t) return w.front().object.translation();
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (time <= w[i].t) {
      const double span = w[i].t - w[i - 1].t;
      const double f = span > 0.0 ? (time - w[i - 1].t) / span : 1.0;
      return (1.0 - f) * w[i - 1].object.translation() + f * w[i].object.translation();
    }
  }
  return w.back().object.translation();
}

struct Kinematics {
  double speed = 0.0, acceleration = 0.0, jerk = 0.0;
};

/// Peak speed, acceleration and jerk of the held object seen at a fixed time step: positions
/// sampled at n + 1 instants h apart (n = max(3, round(T / step)), h = T / n), then forward
/// differences.
Kinematics perceived_kinematics(const Trajectory& trajectory, double step) {
  Kinematics k;
  const double duration = trajectory.waypoints.back().t - trajectory.waypoints.front().t;
  if (!(duration > 0.0)) return k;
  const auto n = static_cast<std::size_t>(std::max(3.0, std::round(duration / step)));
  const double h = duration / static_cast<double>(n);
  std::vector<Eigen::Vector3d> p(n + 1), v(n), a(n - 1);
  for (std::size_t i = 0; i <= n; ++i) p[i] = position_at(trajectory, trajectory.waypoints.front().t + h * static_cast<double>(i));
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = (p[i + 1] - p[i]) / h;
    k.speed = std::max(k.speed, v[i].norm());
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    a[i] = (v[i + 1] - v[i]) / h;
    k.acceleration = std::max(k.acceleration, a[i].norm());
  }
  for (std::size_t i = 0; i + 2 < n; ++i) k.jerk = std::max(k.jerk, ((a[i + 1] - a[i]) / h).norm());
  return k;
}

/// Reversals of the vertical direction of travel: a reversal counts once the height has come
/// back `hysteresis` from its running extreme.
std::size_t vertical_reversals(const Trajectory& trajectory, double hysteresis) {
  int direction = 0;  // +1 rising, -1 falling, 0 not yet moved
  double extreme = trajectory.waypoints.front().object.translation().z();
  std::size_t reversals = 0;
  for (const Waypoint& w : trajectory.waypoints) {
    const double z = w.object.translation().z();
    if (direction == 0) {
      if (std::abs(z - extreme) >= hysteresis) {
        direction = z > extreme ? 1 : -1;
        extreme = z;
      }
    } else if (direction > 0) {
      if (z > extreme) {
        extreme = z;
      } else if (extreme - z >= hysteresis) {
        ++reversals;
        direction = -1;
        extreme = z;
      }
    } else {
      if (z < extreme) {
        extreme = z;
      } else if (z - extreme >= hysteresis) {
        ++reversals;
        direction = 1;
        extreme = z;
      }
    }
  }
  return reversals;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 0.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

double effective(double value, bool larger_is_worse, double strictness) {
  return larger_is_worse ? value / strictness : value * strictness;
}

void check_threshold(const JsonField& field, const PreferenceThreshold& t, const PreferenceInfo& info) {
  if (t.weight < 0.0 || t.weight > 1.0) field.at("weight").fail("must be in [0, 1]");
  if (t.cap < 1.0 || t.cap > 5.0) field.at("cap").fail("must be in [1, 5]");
  if (t.tolerance < 0.0) field.fail("tolerance must be >= 0");
  if (info.larger_is_worse ? !(t.severe > t.tolerance) : !(t.severe < t.tolerance))
    field.fail(std::string("severe must be ") + (info.larger_is_worse ? "larger" : "smaller") +
               " than tolerance (a " + (info.larger_is_worse ? "larger" : "smaller") + " " + info.name + " is worse)");
}

}  // namespace

const PreferenceInfo& preference_info(Preference preference) { return kPreferenceInfo[at_index(preference)]; }

const std::array<Preference, kPreferenceCount>& all_preferences() {
  static const std::array<Preference, kPreferenceCount> all = [] {
    std::array<Preference, kPreferenceCount> a{};
    for (std::size_t i = 0; i < kPreferenceCount; ++i) a[i] = static_cast<Preference>(i);
    return a;
  }();
  return all;
}

std::array<PreferenceThreshold, kPreferenceCount> default_thresholds() {
  std::array<PreferenceThreshold, kPreferenceCount> t{};
  auto set = [&](Preference p, double tolerance, double severe, double weight, double cap) {
    t[at_index(p)] = PreferenceThreshold{tolerance, severe, weight, cap};
  };
  // Reasons for each number are in docs/expert.md.
  set(Preference::kUpright, 15 * kDegree, 70 * kDegree, 0.9, 1.5);
  set(Preference::kFragileLift, 0.10, 0.40, 0.7, 2.5);
  set(Preference::kFragileSpeed, 0.25, 0.75, 0.4, 5.0);
  set(Preference::kFragileAcceleration, 1.0, 5.0, 0.5, 5.0);
  set(Preference::kHeavyOverFragile, 0.0, 0.10, 0.9, 1.5);
  set(Preference::kLiquidOverElectronics, 0.0, 0.5, 0.4, 5.0);
  set(Preference::kLiquidNearElectronics, 0.10, 0.02, 0.4, 5.0);
  set(Preference::kSpillOverElectronics, 15 * kDegree, 45 * kDegree, 1.0, 1.0);
  set(Preference::kSharpNearHuman, 0.60, 0.25, 0.9, 1.5);
  set(Preference::kSharpPointing, 0.5, 0.9, 0.5, 5.0);
  set(Preference::kHotNearHuman, 0.45, 0.15, 0.8, 2.0);
  set(Preference::kOverHuman, 0.0, 0.05, 0.9, 1.5);
  set(Preference::kJerk, 5.0, 30.0, 0.5, 5.0);
  set(Preference::kJointLimits, 0.03, 0.005, 0.4, 5.0);
  set(Preference::kElbowRaise, 0.10, 0.30, 0.4, 5.0);
  set(Preference::kWristBend, 30 * kDegree, 75 * kDegree, 0.3, 5.0);
  set(Preference::kGrazing, 0.03, 0.005, 0.5, 3.0);
  set(Preference::kDetour, 0.3, 1.5, 0.6, 5.0);
  set(Preference::kUpsAndDowns, 0.0, 4.0, 0.4, 5.0);
  return t;
}

ExpertProfile::ExpertProfile() : thresholds(default_thresholds()) {}

nlohmann::json ExpertProfile::to_json() const {
  nlohmann::json preferences = nlohmann::json::object();
  for (Preference p : all_preferences()) {
    const PreferenceThreshold& t = threshold(p);
    preferences[preference_info(p).name] = {{"tolerance", t.tolerance}, {"severe", t.severe}, {"weight", t.weight}, {"cap", t.cap}};
  }
  return {{"name", name},
          {"description", description},
          {"strictness", strictness},
          {"noise_sigma", noise_sigma},
          {"slip_probability", slip_probability},
          {"perception_step", perception_step},
          {"endpoint_radius", endpoint_radius},
          {"pointing_range", pointing_range},
          {"reversal_hysteresis", reversal_hysteresis},
          {"preferences", preferences}};
}

ExpertProfile ExpertProfile::from_json(const JsonField& field) {
  field.allow_only({"name", "description", "strictness", "noise_sigma", "slip_probability", "perception_step",
                    "endpoint_radius", "pointing_range", "reversal_hysteresis", "preferences"});
  ExpertProfile profile;
  if (auto f = field.find("name")) profile.name = f->as_nonempty_string();
  if (auto f = field.find("description")) profile.description = f->as_string();
  if (auto f = field.find("strictness")) profile.strictness = f->as_positive_number();
  auto non_negative = [](const JsonField& f) {
    const double v = f.as_number();
    if (v < 0.0) f.fail("must be >= 0");
    return v;
  };
  if (auto f = field.find("noise_sigma")) profile.noise_sigma = non_negative(*f);
  if (auto f = field.find("slip_probability")) {
    profile.slip_probability = f->as_number();
    if (profile.slip_probability < 0.0 || profile.slip_probability > 1.0) f->fail("must be in [0, 1]");
  }
  if (auto f = field.find("perception_step")) profile.perception_step = f->as_positive_number();
  if (auto f = field.find("endpoint_radius")) profile.endpoint_radius = non_negative(*f);
  if (auto f = field.find("pointing_range")) profile.pointing_range = non_negative(*f);
  if (auto f = field.find("reversal_hysteresis")) profile.reversal_hysteresis = f->as_positive_number();
  if (auto preferences = field.find("preferences")) {
    if (!preferences->value().is_object()) preferences->fail("expected an object");
    for (const auto& [key, value] : preferences->value().items()) {
      (void)value;
      const Preference* found = nullptr;
      for (const Preference& p : all_preferences())
        if (key == preference_info(p).name) found = &p;
      if (!found) preferences->at(key).fail("unknown preference");
      const JsonField entry = preferences->at(key);
      entry.allow_only({"tolerance", "severe", "weight", "cap"});
      PreferenceThreshold& t = profile.threshold(*found);
      if (auto f = entry.find("tolerance")) t.tolerance = f->as_number();
      if (auto f = entry.find("severe")) t.severe = f->as_number();
      if (auto f = entry.find("weight")) t.weight = f->as_number();
      if (auto f = entry.find("cap")) t.cap = f->as_number();
      check_threshold(entry, t, preference_info(*found));
    }
  }
  return profile;
}

std::vector<std::string> builtin_user_names() { return {"expert", "h1", "h2", "g1", "g2", "g3", "g4", "g5"}; }

ExpertProfile builtin_user(const std::string& name, const std::string& field) {
  ExpertProfile p;
  p.name = name;
  auto weight = [&](Preference pref, double w) { p.threshold(pref).weight = w; };
  if (name == "expert") {
    p.description = "the reference labeller: the paper's expert, default thresholds, little noise";
  } else if (name == "h1") {
    p.description = "household user, safety first: strict about people and electronics";
    p.strictness = 1.15;
    p.noise_sigma = 0.40;
    p.slip_probability = 0.05;
    weight(Preference::kSharpNearHuman, 1.0);
    weight(Preference::kHotNearHuman, 1.0);
    weight(Preference::kLiquidNearElectronics, 0.7);
    weight(Preference::kDetour, 0.4);
  } else if (name == "h2") {
    p.description = "household user, relaxed and impatient: minds long and wandering paths most";
    p.strictness = 0.85;
    p.noise_sigma = 0.45;
    p.slip_probability = 0.05;
    weight(Preference::kDetour, 0.8);
    weight(Preference::kUpsAndDowns, 0.6);
    weight(Preference::kElbowRaise, 0.2);
    weight(Preference::kWristBend, 0.1);
  } else if (name == "g1") {
    p.description = "grocery user, careful with fragile goods";
    p.strictness = 1.1;
    p.noise_sigma = 0.40;
    p.slip_probability = 0.04;
    weight(Preference::kFragileLift, 0.9);
    weight(Preference::kFragileAcceleration, 0.7);
    weight(Preference::kHeavyOverFragile, 1.0);
  } else if (name == "g2") {
    p.description = "grocery user, lenient overall";
    p.strictness = 0.75;
    p.noise_sigma = 0.45;
    p.slip_probability = 0.05;
  } else if (name == "g3") {
    p.description = "grocery user, minds jerky and contorted motion";
    p.noise_sigma = 0.40;
    p.slip_probability = 0.04;
    weight(Preference::kJerk, 0.8);
    weight(Preference::kUpsAndDowns, 0.6);
    weight(Preference::kJointLimits, 0.6);
    weight(Preference::kElbowRaise, 0.6);
    weight(Preference::kWristBend, 0.5);
  } else if (name == "g4") {
    p.description = "grocery user, inconsistent: default thresholds, much noise";
    p.noise_sigma = 0.65;
    p.slip_probability = 0.10;
  } else if (name == "g5") {
    p.description = "grocery user, strict overall";
    p.strictness = 1.3;
    p.noise_sigma = 0.35;
    p.slip_probability = 0.03;
  } else {
    std::string known;
    for (const auto& n : builtin_user_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("", field, "unknown user \"" + name + "\" (built-in users: " + known + ")");
  }
  return p;
}

SimulatedExpert::SimulatedExpert(ExpertProfile profile) : profile_(std::move(profile)) {}

namespace {

/// What the held object and the scene's objects are, as far as the preferences ask: the held
/// object's attributes and blade, the objects that are humans, fragile or electronic, and the
/// top of the table.
struct SceneRoles {
  bool liquid = false, fragile = false, heavy = false, sharp = false, hot = false;
  std::optional<Eigen::Vector3d> blade;
  std::vector<bool> is_human, is_fragile, is_electronic;
  bool any_human = false, any_fragile = false, any_electronic = false;
  std::optional<double> table_top;
};

SceneRoles scene_roles(const Scene& scene, const CollisionWorld& world) {
  SceneRoles roles;
  const AttributeMask held = scene.manipulated.attributes;
  roles.liquid = has_attribute(scene, held, "liquid");
  roles.fragile = has_attribute(scene, held, "fragile");
  roles.heavy = has_attribute(scene, held, "heavy");
  roles.sharp = has_attribute(scene, held, "sharp");
  roles.hot = has_attribute(scene, held, "hot");
  roles.blade = blade_axis(scene.manipulated.shape);
  const std::size_t count = scene.objects.size();
  roles.is_human.resize(count);
  roles.is_fragile.resize(count);
  roles.is_electronic.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const AttributeMask m = scene.objects[k].attributes;
    roles.is_human[k] = has_attribute(scene, m, "human");
    roles.is_fragile[k] = has_attribute(scene, m, "fragile");
    roles.is_electronic[k] = has_attribute(scene, m, "electronic");
    roles.any_human = roles.any_human || roles.is_human[k];
    roles.any_fragile = roles.any_fragile || roles.is_fragile[k];
    roles.any_electronic = roles.any_electronic || roles.is_electronic[k];
  }
  if (scene.table)
    if (const auto k = scene.find_object(*scene.table)) roles.table_top = world.object_bounds(*k).max().z();
  return roles;
}

/// Which preferences apply to the task.
void set_applicable(TrajectoryAssessment& a, const Scene& scene, const CollisionWorld& world, const SceneRoles& r,
                    const std::vector<Waypoint>& waypoints) {
  auto set_applies = [&](Preference p, bool applies) { a.applies[at_index(p)] = applies; };
  set_applies(Preference::kUpright, r.liquid || is_flower(scene.manipulated.name));
  set_applies(Preference::kFragileLift, r.fragile);
  set_applies(Preference::kFragileSpeed, r.fragile);
  set_applies(Preference::kFragileAcceleration, r.fragile);
  set_applies(Preference::kHeavyOverFragile, r.heavy && r.any_fragile);
  set_applies(Preference::kLiquidOverElectronics, r.liquid && r.any_electronic);
  set_applies(Preference::kLiquidNearElectronics, r.liquid && r.any_electronic);
  set_applies(Preference::kSpillOverElectronics, r.liquid && r.any_electronic);
  set_applies(Preference::kSharpNearHuman, r.sharp && r.any_human);
  set_applies(Preference::kSharpPointing, r.sharp && r.any_human && r.blade.has_value());
  set_applies(Preference::kHotNearHuman, r.hot && r.any_human);
  set_applies(Preference::kOverHuman, r.any_human);
  set_applies(Preference::kJerk, true);
  set_applies(Preference::kJointLimits, waypoints.front().q.size() == static_cast<Eigen::Index>(world.robot().dof()));
  set_applies(Preference::kElbowRaise, true);
  set_applies(Preference::kWristBend, true);
  set_applies(Preference::kGrazing, std::any_of(scene.objects.begin(), scene.objects.end(),
                                               [&](const SceneObject& o) { return o.surface || (scene.table && o.name == *scene.table); }));
  set_applies(Preference::kDetour, true);
  set_applies(Preference::kUpsAndDowns, true);
}

/// What the expert sees along the trajectory, waypoint by waypoint: the held object's gap to
/// its support, what it passes over and near, and the arm's posture against its start.
struct PathTally {
  std::vector<double> support_gap;
  std::size_t over_fragile = 0, over_electronics = 0, over_human = 0;
  double min_human = kInfinity, min_electronics = kInfinity, min_graze = kInfinity, pointing = 0.0;
  double joint_margin = kInfinity, elbow_raise = 0.0, wrist_bend = 0.0, spill_tilt = 0.0;
};

/// The distances of waypoint `w` (object at `p`) to the scene's objects: what it is above,
/// how near humans and electronics it comes, how far its blade points at a human.
void tally_distances(PathTally& t, const std::vector<ObjectDistance>& distances, const SceneRoles& r, const Waypoint& w,
                     const Eigen::Vector3d& p, bool in_transit, double tilt, const ExpertProfile& profile) {
  bool above_fragile = false, above_electronic = false, above_human = false;
  for (const ObjectDistance& d : distances) {
    const std::size_t k = d.object;
    if (r.is_fragile[k] && d.below) above_fragile = true;
    if (r.is_electronic[k] && d.below) above_electronic = true;
    if (r.is_human[k] && d.below) above_human = true;
    if (r.is_human[k]) {
      t.min_human = std::min(t.min_human, d.distance);
      if (r.blade && d.distance < profile.pointing_range) {
        const Eigen::Vector3d toward = d.on_object - p;
        if (toward.norm() > 1e-9)
          t.pointing = std::max(t.pointing, std::abs((w.object.linear() * *r.blade).dot(toward.normalized())));
      }
    }
    if (in_transit && r.is_electronic[k]) t.min_electronics = std::min(t.min_electronics, d.distance);
  }
  t.over_fragile += above_fragile ? 1 : 0;
  t.over_electronics += above_electronic ? 1 : 0;
  if (above_electronic) t.spill_tilt = std::max(t.spill_tilt, tilt);
  t.over_human += above_human ? 1 : 0;
}

/// The waypoints in turn: the held object's path length and tilt (kUpright) go to the
/// assessment, the rest to the tally.
PathTally tally_path(TrajectoryAssessment& a, const Scene& scene, const CollisionWorld& world, const SceneRoles& roles,
                     const std::vector<Waypoint>& waypoints, const ExpertProfile& profile) {
  auto measure = [&](Preference p) -> double& { return a.measure[at_index(p)]; };
  const RobotModel& robot = world.robot();
  // The object-frame axis that points up at the goal: "upright" is that axis vertical.
  const Eigen::Vector3d up_in_object = scene.manipulated.goal.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d start_position = waypoints.front().object.translation();
  const Eigen::Vector3d goal_position = waypoints.back().object.translation();
  a.straight_line = (goal_position - start_position).norm();

  CollisionWorkspace workspace = world.make_workspace();
  PathTally t;
  t.support_gap.assign(waypoints.size(), 0.0);
  const Waypoint& first = waypoints.front();
  const double start_raise = first.elbow.z() - first.shoulder.z();
  const double start_bend = angle_between(first.wrist - first.elbow, first.tool.translation() - first.wrist);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Waypoint& w = waypoints[i];
    const Eigen::Vector3d p = w.object.translation();
    if (i > 0) a.object_length += (p - waypoints[i - 1].object.translation()).norm();
    const double tilt = angle_between(w.object.linear() * up_in_object, Eigen::Vector3d::UnitZ());
    measure(Preference::kUpright) = std::max(measure(Preference::kUpright), tilt);
    const bool in_transit =
        (p - start_position).norm() > profile.endpoint_radius && (p - goal_position).norm() > profile.endpoint_radius;

    const std::vector<ObjectDistance> distances = world.object_distances(w.object, workspace);
    const Clearance clearance = world.clearance(w.object, workspace, &distances);
    if (std::isfinite(clearance.vertical)) {
      t.support_gap[i] = clearance.vertical;
    } else {
      const Eigen::AlignedBox3d bounds = world_bounds(scene.manipulated.shape, w.object);
      const double bottom = bounds.isEmpty() ? p.z() : bounds.min().z();
      t.support_gap[i] = std::max(0.0, bottom - roles.table_top.value_or(0.0));
    }
    tally_distances(t, distances, roles, w, p, in_transit, tilt, profile);
    // Grazing: coming within a few millimetres of a support surface (its top or its edge)
    // away from the start and goal, where the object is placed or picked up.
    if (in_transit) t.min_graze = std::min({t.min_graze, clearance.vertical, clearance.horizontal, clearance.table});

    // The arm, against its start posture (the robot's given ready pose): joint-limit margins
    // in transit, elbow rise, wrist bend.
    if (in_transit && a.relevant(Preference::kJointLimits)) {
      for (std::size_t j = 0; j < robot.dof(); ++j) {
        const ChainJoint& joint = robot.joints()[j];
        if (joint.continuous() || !(joint.upper > joint.lower)) continue;
        const double q = w.q[static_cast<Eigen::Index>(j)];
        t.joint_margin =
            std::min(t.joint_margin, std::min(q - joint.lower, joint.upper - q) / (joint.upper - joint.lower));
      }
    }
    t.elbow_raise = std::max(t.elbow_raise, w.elbow.z() - w.shoulder.z() - start_raise);
    t.wrist_bend =
        std::max(t.wrist_bend, angle_between(w.wrist - w.elbow, w.tool.translation() - w.wrist) - start_bend);
  }
  return t;
}

/// The measures of the path's tally and of the trajectory's perceived kinematics and shape.
void record_measures(TrajectoryAssessment& a, const PathTally& t, const Trajectory& trajectory,
                     const ExpertProfile& profile) {
  auto measure = [&](Preference p) -> double& { return a.measure[at_index(p)]; };
  const double n = static_cast<double>(trajectory.waypoints.size());
  const double end_gap = std::max(t.support_gap.front(), t.support_gap.back());
  measure(Preference::kFragileLift) =
      std::max(0.0, *std::max_element(t.support_gap.begin(), t.support_gap.end()) - end_gap);
  const Kinematics kinematics = perceived_kinematics(trajectory, profile.perception_step);
  a.peak_speed = kinematics.speed;
  a.peak_acceleration = kinematics.acceleration;
  a.peak_jerk = kinematics.jerk;
  measure(Preference::kFragileSpeed) = kinematics.speed;
  measure(Preference::kFragileAcceleration) = kinematics.acceleration;
  measure(Preference::kJerk) = kinematics.jerk;
  measure(Preference::kHeavyOverFragile) = static_cast<double>(t.over_fragile) / n;
  measure(Preference::kLiquidOverElectronics) = static_cast<double>(t.over_electronics) / n;
  measure(Preference::kOverHuman) = static_cast<double>(t.over_human) / n;
  measure(Preference::kLiquidNearElectronics) = t.min_electronics;
  measure(Preference::kSharpNearHuman) = t.min_human;
  measure(Preference::kHotNearHuman) = t.min_human;
  measure(Preference::kSharpPointing) = t.pointing;
  measure(Preference::kJointLimits) = t.joint_margin;
  measure(Preference::kElbowRaise) = t.elbow_raise;
  measure(Preference::kSpillOverElectronics) = t.spill_tilt;
  measure(Preference::kWristBend) = t.wrist_bend;
  measure(Preference::kGrazing) = t.min_graze;
  a.vertical_reversals = vertical_reversals(trajectory, profile.reversal_hysteresis);
  measure(Preference::kUpsAndDowns) = a.vertical_reversals > 1 ? static_cast<double>(a.vertical_reversals - 1) : 0.0;
  a.reference_length = a.straight_line;
  measure(Preference::kDetour) = a.straight_line > 1e-9 ? std::max(0.0, a.object_length / a.straight_line - 1.0) : 0.0;
}

}  // namespace

TrajectoryAssessment SimulatedExpert::assess(const Scene& scene, const CollisionWorld& world,
                                             const Trajectory& trajectory) const {
  TrajectoryAssessment a;
  for (Preference p : all_preferences()) a.measure[at_index(p)] = preference_info(p).larger_is_worse ? 0.0 : kInfinity;
  const auto& waypoints = trajectory.waypoints;
  if (waypoints.size() < 2) return a;
  const SceneRoles roles = scene_roles(scene, world);
  set_applicable(a, scene, world, roles, waypoints);
  const PathTally tally = tally_path(a, scene, world, roles, waypoints, profile_);
  record_measures(a, tally, trajectory, profile_);
  // Measures that do not apply keep their no-violation value.
  for (Preference p : all_preferences())
    if (!a.relevant(p)) a.measure[at_index(p)] = preference_info(p).larger_is_worse ? 0.0 : kInfinity;
  return a;
}

std::vector<TrajectoryAssessment> SimulatedExpert::assess_candidates(const Scene& scene, const CollisionWorld& world,
                                                                     const std::vector<Trajectory>& candidates) const {
  std::vector<TrajectoryAssessment> assessments;
  assessments.reserve(candidates.size());
  double shortest = kInfinity;
  for (const Trajectory& t : candidates) {
    assessments.push_back(assess(scene, world, t));
    shortest = std::min(shortest, assessments.back().object_length);
  }
  for (TrajectoryAssessment& a : assessments) {
    a.reference_length = std::max(shortest, a.straight_line);
    a.measure[at_index(Preference::kDetour)] =
        a.reference_length > 1e-9 ? std::max(0.0, a.object_length / a.reference_length - 1.0) : 0.0;
  }
  return assessments;
}

UtilityBreakdown SimulatedExpert::explain(const TrajectoryAssessment& assessment) const {
  UtilityBreakdown b;
  double kept = 1.0;  // product of (1 - penalty): the share of the scale no preference took
  for (Preference p : all_preferences()) {
    const std::size_t i = at_index(p);
    if (!assessment.applies[i]) continue;
    const PreferenceInfo& info = preference_info(p);
    const PreferenceThreshold& t = profile_.thresholds[i];
    const double tolerance = effective(t.tolerance, info.larger_is_worse, profile_.strictness);
    const double severe = effective(t.severe, info.larger_is_worse, profile_.strictness);
    const double m = assessment.measure[i];
    // Fraction of the way from tolerance to severe; infinite distances are no violation.
    double ramp = 0.0;
    if (info.larger_is_worse ? m > tolerance : m < tolerance) ramp = (m - tolerance) / (severe - tolerance);
    if (ramp >= 1.0) b.cap = std::min(b.cap, t.cap);
    b.penalty[i] = t.weight * std::clamp(ramp, 0.0, 1.0);
    kept *= 1.0 - b.penalty[i];
  }
  b.utility = std::clamp(std::min(1.0 + 4.0 * kept, b.cap), 1.0, 5.0);
  return b;
}

double SimulatedExpert::score(const Scene& scene, const CollisionWorld& world, const Trajectory& trajectory) const {
  return utility(assess(scene, world, trajectory));
}

std::vector<double> SimulatedExpert::scores(const Scene& scene, const CollisionWorld& world,
                                            const std::vector<Trajectory>& candidates) const {
  std::vector<double> s;
  for (const TrajectoryAssessment& a : assess_candidates(scene, world, candidates)) s.push_back(utility(a));
  return s;
}

int SimulatedExpert::noisy_label(double utility, Rng& rng) const {
  const double noise = standard_normal(rng);  // always drawn, so the stream does not depend on sigma
  const double slip = uniform(rng, 0.0, 1.0);
  const double direction = uniform(rng, 0.0, 1.0);
  int label = static_cast<int>(std::lround(std::clamp(utility + profile_.noise_sigma * noise, 1.0, 5.0)));
  if (slip < profile_.slip_probability) {
    if (label == 1) label = 2;
    else if (label == 5) label = 4;
    else label += direction < 0.5 ? -1 : 1;
  }
  return label;
}

std::vector<int> SimulatedExpert::label(const Scene& scene, const CollisionWorld& world,
                                        const std::vector<Trajectory>& candidates, Rng& rng) const {
  std::vector<int> labels;
  for (double u : scores(scene, world, candidates)) labels.push_back(noisy_label(u, rng));
  return labels;
}

}  // namespace coactive
