#include "coactive/planning/trajectory.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "coactive/collision/collision_world.h"
#include "coactive/planning/time_parameterization.h"

namespace coactive {
namespace {

/// Sets a waypoint's tool, object and landmark frames from its configuration by FK.
void set_frames(const CollisionWorld& world, Waypoint& w, std::vector<Pose>& frames) {
  const RobotModel& robot = world.robot();
  robot.forward_kinematics(w.q, frames);
  w.tool = frames.back();
  w.object = world.held_pose(w.tool);
  w.shoulder = frames[robot.shoulder_frame()].translation();
  w.elbow = frames[robot.elbow_frame()].translation();
  w.wrist = frames[robot.wrist_frame()].translation();
}

}  // namespace

std::vector<Eigen::VectorXd> Trajectory::configurations() const {
  std::vector<Eigen::VectorXd> out;
  out.reserve(waypoints.size());
  for (const Waypoint& w : waypoints) out.push_back(w.q);
  return out;
}

double joint_path_length(const std::vector<Eigen::VectorXd>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

std::vector<Eigen::VectorXd> resample_path(const std::vector<Eigen::VectorXd>& path, std::size_t count) {
  std::vector<double> cumulative(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) cumulative[i] = cumulative[i - 1] + (path[i] - path[i - 1]).norm();
  const double total = cumulative.back();
  std::vector<Eigen::VectorXd> samples;
  samples.reserve(count);
  std::size_t segment = 0;
  for (std::size_t k = 0; k < count; ++k) {
    if (k + 1 == count || total <= 0.0 || path.size() == 1) {
      samples.push_back(k + 1 == count ? path.back() : path.front());
      continue;
    }
    const double s = total * static_cast<double>(k) / static_cast<double>(count - 1);
    while (segment + 2 < path.size() && cumulative[segment + 1] < s) ++segment;
    const double span = cumulative[segment + 1] - cumulative[segment];
    const double f = span > 0.0 ? std::clamp((s - cumulative[segment]) / span, 0.0, 1.0) : 0.0;
    samples.push_back(path[segment] + f * (path[segment + 1] - path[segment]));
  }
  return samples;
}

Trajectory untimed_trajectory(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& configurations) {
  Trajectory trajectory;
  std::vector<Pose> frames;
  trajectory.waypoints.reserve(configurations.size());
  for (std::size_t i = 0; i < configurations.size(); ++i) {
    Waypoint w;
    w.q = configurations[i];
    set_frames(world, w, frames);
    if (i > 0) {
      trajectory.joint_length += (w.q - trajectory.waypoints.back().q).norm();
      trajectory.object_length += (w.object.translation() - trajectory.waypoints.back().object.translation()).norm();
    }
    trajectory.waypoints.push_back(std::move(w));
  }
  return trajectory;
}

Trajectory trajectory_from_waypoints(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& configurations,
                                     const TimeParameterizationOptions& timing) {
  Trajectory trajectory = untimed_trajectory(world, configurations);
  time_trajectory(trajectory, world.robot(), timing);
  return trajectory;
}

Trajectory make_trajectory(const CollisionWorld& world, const std::vector<Eigen::VectorXd>& path, std::size_t count,
                           const TimeParameterizationOptions& timing) {
  return trajectory_from_waypoints(world, resample_path(path, count), timing);
}

double object_path_distance(const Trajectory& a, const Trajectory& b) {
  const std::size_t n = std::min(a.waypoints.size(), b.waypoints.size());
  if (n == 0) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    sum += (a.waypoints[i].object.translation() - b.waypoints[i].object.translation()).norm();
  return sum / static_cast<double>(n);
}

namespace {

/// `size` finite numbers (joint velocities or accelerations).
Eigen::VectorXd joint_vector(const JsonField& field, std::size_t size) {
  const std::vector<double> values = field.as_number_array();
  if (values.size() != size) field.fail("expected " + std::to_string(size) + " joint values");
  Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  if (!out.allFinite()) field.fail("joint values must be finite numbers");
  return out;
}

/// Appends a read waypoint, adding to the trajectory's joint and object path lengths.
void append_waypoint(Trajectory& trajectory, Waypoint w) {
  if (!trajectory.waypoints.empty()) {
    trajectory.joint_length += (w.q - trajectory.waypoints.back().q).norm();
    trajectory.object_length += (w.object.translation() - trajectory.waypoints.back().object.translation()).norm();
  }
  trajectory.waypoints.push_back(std::move(w));
}

/// A waypoint's time stamp against the trajectory so far: within [0, kMaxTrajectoryDuration],
/// not before the last one, and not the last one's time at another configuration (a jump in no
/// time). `w.q` is set.
void check_time_stamp(const JsonField& field, const Waypoint& w, const Trajectory& trajectory) {
  if (!(w.t >= 0.0 && w.t <= kMaxTrajectoryDuration)) {
    std::ostringstream text;
    text << "a time stamp must lie in [0, " << kMaxTrajectoryDuration << "] s, got " << w.t;
    field.fail(text.str());
  }
  if (trajectory.waypoints.empty()) return;
  const Waypoint& last = trajectory.waypoints.back();
  if (w.t < last.t) field.fail("time stamps must not decrease");
  if (w.t == last.t && (w.q - last.q).norm() > 1e-12)
    field.fail("the same time stamp as the waypoint before, at another configuration (a jump in no time)");
}

/// A trajectory from a ROS 2 trajectory_msgs/JointTrajectory message: joints matched to the
/// chain by name (any order), the first point's positions wrapped as the robot wraps them and
/// continuous joints unwrapped from there on, time from
/// time_from_start, frames by forward kinematics.
Trajectory joint_trajectory_message(const JsonField& message, const CollisionWorld& world, const std::string& id,
                                    const TimeParameterizationOptions& timing) {
  const RobotModel& robot = world.robot();
  message.allow_only({"header", "joint_names", "points"});
  const JsonField names_field = message.at("joint_names");
  const std::vector<std::string> names = names_field.as_string_array();
  const std::vector<std::string> chain = robot.joint_names();
  std::vector<std::size_t> column(chain.size());
  for (const std::string& name : names)
    if (std::find(chain.begin(), chain.end(), name) == chain.end())
      names_field.fail("names joint '" + name + "', which is not on the scene robot's chain");
  for (std::size_t j = 0; j < chain.size(); ++j) {
    const auto found = std::find(names.begin(), names.end(), chain[j]);
    if (found == names.end()) names_field.fail("the chain's joint '" + chain[j] + "' is missing");
    column[j] = static_cast<std::size_t>(found - names.begin());
  }
  if (names.size() != chain.size()) names_field.fail("a joint is named twice");
  std::vector<bool> continuous;
  for (const ChainJoint& joint : robot.joints()) continuous.push_back(joint.continuous());
  const JsonField points = message.at("points");
  if (points.array_size() < 2) points.fail("a trajectory needs at least 2 points");
  Trajectory trajectory;
  trajectory.id = id;
  trajectory.method = "joint-trajectory";
  std::vector<Pose> frames;
  // Timed by the planner when every point has velocities and accelerations (MoveIt's do);
  // otherwise (absent, or the empty lists of a message that leaves them unset) timed here
  // (time_trajectory).
  bool timed = true;
  auto given = [](const JsonField& point, const char* key) {
    return point.has(key) && point.value().at(key).is_array() && !point.value().at(key).empty();
  };
  for (std::size_t k = 0; k < points.array_size(); ++k)
    timed = timed && given(points.at(k), "velocities") && given(points.at(k), "accelerations");
  auto chain_order = [&](const JsonField& field, const char* what) {
    const std::vector<double> values = field.as_number_array();
    if (values.size() != names.size()) field.fail("expected " + std::to_string(names.size()) + " " + what);
    Eigen::VectorXd out(static_cast<Eigen::Index>(chain.size()));
    for (std::size_t j = 0; j < chain.size(); ++j) out[static_cast<Eigen::Index>(j)] = values[column[j]];
    return out;
  };
  for (std::size_t k = 0; k < points.array_size(); ++k) {
    const JsonField p = points.at(k);
    p.allow_only({"positions", "velocities", "accelerations", "effort", "time_from_start"});
    const JsonField positions = p.at("positions");
    Waypoint w;
    w.q = chain_order(positions, "positions");
    if (timed) {
      w.qd = chain_order(p.at("velocities"), "velocities");
      w.qdd = chain_order(p.at("accelerations"), "accelerations");
    }
    // The first point wrapped; then a continuous joint moves the short way from the point
    // before (as the sampler's paths do, which pass pi unwrapped): wrapped point by point, a
    // roll through pi would count 2 pi more.
    w.q = trajectory.waypoints.empty() ? robot.wrap(w.q) : nearest_turns(w.q, trajectory.waypoints.back().q, continuous);
    if (!robot.within_limits(w.q, 1e-9)) positions.fail("a joint value is outside its limits");
    const JsonField time = p.at("time_from_start");
    time.allow_only({"sec", "nanosec"});
    const double sec = time.at("sec").as_number(), nanosec = time.at("nanosec").as_number();
    if (sec != std::floor(sec) || nanosec != std::floor(nanosec) || nanosec < 0 || nanosec >= 1e9)
      time.fail("expected whole sec and nanosec in [0, 1e9)");
    w.t = sec + nanosec * 1e-9;
    check_time_stamp(time, w, trajectory);
    set_frames(world, w, frames);
    append_waypoint(trajectory, std::move(w));
  }
  trajectory.duration = trajectory.waypoints.back().t - trajectory.waypoints.front().t;
  if (!timed) time_trajectory(trajectory, robot, timing);
  return trajectory;
}

/// Trajectories in one of the ROS formats (docs/planning.md, *Candidates planned elsewhere*),
/// or nothing when the document is a coactive trajectory set.
std::optional<std::vector<Trajectory>> ros_trajectories(const JsonField& document, const CollisionWorld& world,
                                                        const TimeParameterizationOptions& timing) {
  const nlohmann::json& value = document.value();
  std::vector<Trajectory> out;
  auto id_of = [](std::size_t i) {
    std::ostringstream text;
    text << "jt" << std::setw(2) << std::setfill('0') << i;
    return text.str();
  };
  if (value.is_array()) {  // JointTrajectory or RobotTrajectory messages
    for (std::size_t i = 0; i < document.array_size(); ++i) {
      const JsonField entry = document.at(i);
      out.push_back(joint_trajectory_message(entry.has("joint_trajectory") && !entry.has("points") ? entry.at("joint_trajectory") : entry,
                                             world, id_of(i), timing));
    }
    return out;
  }
  if (!value.is_object()) return std::nullopt;
  if (value.contains("points")) return std::vector<Trajectory>{joint_trajectory_message(document, world, id_of(0), timing)};
  if (value.contains("joint_trajectory") && !value.contains("trajectories"))  // moveit_msgs/RobotTrajectory
    return std::vector<Trajectory>{joint_trajectory_message(document.at("joint_trajectory"), world, id_of(0), timing)};
  if (value.value("format", "") == "coactive-joint-trajectories") {
    // As a trajectory set: timed for another scene, it would be ranked against the wrong objects.
    if (const auto scene = document.find("scene"); scene && scene->as_string() != world.scene().name)
      scene->fail("the trajectories were planned for scene '" + scene->as_string() + "', not for the scene given ('" +
                  world.scene().name + "')");
    if (const auto robot = document.find("robot"); robot && robot->as_string() != world.robot().name())
      robot->fail("the trajectories were timed for robot '" + robot->as_string() + "', not for the scene's robot ('" +
                  world.robot().name() + "')");
    const JsonField list = document.at("trajectories");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < list.array_size(); ++i) {
      const JsonField entry = list.at(i);
      const std::string id = entry.at("id").as_nonempty_string();
      if (!ids.insert(id).second) entry.at("id").fail("the id '" + id + "' is used twice");
      out.push_back(joint_trajectory_message(entry.at("joint_trajectory"), world, id, timing));
    }
    return out;
  }
  return std::nullopt;
}

}  // namespace

std::vector<Trajectory> trajectories_from_json(const JsonField& document, const CollisionWorld& world,
                                               const TimeParameterizationOptions& timing) {
  if (auto ros = ros_trajectories(document, world, timing)) return std::move(*ros);
  const RobotModel& robot = world.robot();
  // A set planned for another scene or robot would be featurised and ranked against the wrong
  // objects without any error: the names, when the set has them, must match.
  if (const auto scene = document.find("scene")) {
    const std::string name = scene->as_string();
    if (name != world.scene().name)
      scene->fail("the set was planned for scene '" + name + "', not for the scene given ('" + world.scene().name + "')");
  }
  if (const auto robot_name = document.find("robot")) {
    const std::string name = robot_name->as_string();
    if (name != robot.name())
      robot_name->fail("the set was planned for robot '" + name + "', not for the scene's robot ('" + robot.name() + "')");
  }
  const JsonField names = document.at("joint_names");
  if (names.as_string_array() != robot.joint_names()) {
    std::string expected;
    for (const auto& n : robot.joint_names()) expected += (expected.empty() ? "" : ", ") + n;
    names.fail("the joints differ from the scene robot's chain (" + expected + ")");
  }
  const JsonField list = document.at("trajectories");
  std::vector<Trajectory> out;
  std::set<std::string> ids;
  std::vector<Pose> frames;
  for (std::size_t i = 0; i < list.array_size(); ++i) {
    const JsonField entry = list.at(i);
    Trajectory trajectory;
    const JsonField id = entry.at("id");
    trajectory.id = id.as_nonempty_string();
    if (!ids.insert(trajectory.id).second) id.fail("the id '" + trajectory.id + "' is used twice");
    if (const auto method = entry.find("method")) trajectory.method = method->as_string();
    const JsonField waypoints = entry.at("waypoints");
    if (waypoints.array_size() < 2) waypoints.fail("a trajectory needs at least 2 waypoints");
    for (std::size_t k = 0; k < waypoints.array_size(); ++k) {
      const JsonField wf = waypoints.at(k);
      Waypoint w;
      w.t = wf.at("t").as_number();
      const JsonField q = wf.at("q");
      const std::vector<double> values = q.as_number_array();
      if (values.size() != robot.dof()) q.fail("expected " + std::to_string(robot.dof()) + " joint values");
      w.q = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
      check_time_stamp(wf.at("t"), w, trajectory);
      if (!robot.within_limits(w.q, 1e-9)) q.fail("a joint value is outside its limits");
      // Velocities and accelerations: both or neither (a set written before they were kept).
      if (wf.has("qd") || wf.has("qdd")) {
        w.qd = joint_vector(wf.at("qd"), robot.dof());
        w.qdd = joint_vector(wf.at("qdd"), robot.dof());
      }
      set_frames(world, w, frames);
      append_waypoint(trajectory, std::move(w));
    }
    trajectory.duration = trajectory.waypoints.back().t - trajectory.waypoints.front().t;
    out.push_back(std::move(trajectory));
  }
  return out;
}

namespace {
nlohmann::json point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

nlohmann::json trajectory_to_json(const Trajectory& trajectory) {
  nlohmann::json waypoints = nlohmann::json::array();
  for (const Waypoint& w : trajectory.waypoints) {
    nlohmann::json entry = {{"t", w.t},
                            {"q", std::vector<double>(w.q.data(), w.q.data() + w.q.size())},
                            {"object", pose_to_json(w.object)},
                            {"tool", pose_to_json(w.tool)},
                            {"elbow", point(w.elbow)},
                            {"wrist", point(w.wrist)},
                            {"shoulder", point(w.shoulder)}};
    if (w.qd.size() > 0) {
      entry["qd"] = std::vector<double>(w.qd.data(), w.qd.data() + w.qd.size());
      entry["qdd"] = std::vector<double>(w.qdd.data(), w.qdd.data() + w.qdd.size());
    }
    waypoints.push_back(std::move(entry));
  }
  return {{"id", trajectory.id},
          {"duration", trajectory.duration},
          {"method", trajectory.method},
          {"joint_length", trajectory.joint_length},
          {"object_length", trajectory.object_length},
          {"diversity", trajectory.diversity},
          {"waypoints", waypoints}};
}

nlohmann::json trajectory_set_to_json(const std::string& scene, const RobotModel& robot,
                                      const std::vector<Trajectory>& trajectories, const nlohmann::json& info) {
  nlohmann::json list = nlohmann::json::array();
  for (const Trajectory& t : trajectories) list.push_back(trajectory_to_json(t));
  nlohmann::json document = {{"scene", scene},
                             {"robot", robot.name()},
                             {"arm", robot.arm()},
                             {"joint_names", robot.joint_names()},
                             {"trajectories", list}};
  for (const auto& [key, value] : info.items()) document[key] = value;
  return document;
}

}  // namespace coactive
