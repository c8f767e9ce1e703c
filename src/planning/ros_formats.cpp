// ROS 2 JointTrajectory messages as JSON and YAML.
#include "coactive/planning/ros_formats.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace coactive {

namespace {

/// A duration as builtin_interfaces/Duration: whole seconds and nanoseconds in [0, 1e9).
std::pair<long long, long long> duration_of(double seconds) {
  auto total = static_cast<long long>(std::llround(seconds * 1e9));
  return {total / 1000000000LL, total % 1000000000LL};
}

std::vector<double> values(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

std::string yaml_list(const Eigen::VectorXd& v) {
  std::ostringstream text;
  text << std::setprecision(17) << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) text << (i ? ", " : "") << v[i];
  text << "]";
  return text.str();
}

}  // namespace

nlohmann::json joint_trajectory_to_json(const std::vector<std::string>& joint_names, const TimedTrajectory& timed,
                                        const std::string& frame_id) {
  nlohmann::json points = nlohmann::json::array();
  for (const TimedSample& s : timed.samples) {
    const auto [sec, nanosec] = duration_of(s.t);
    points.push_back({{"positions", values(s.position)},
                      {"velocities", values(s.velocity)},
                      {"accelerations", values(s.acceleration)},
                      {"effort", nlohmann::json::array()},
                      {"time_from_start", {{"sec", sec}, {"nanosec", nanosec}}}});
  }
  return {{"header", {{"stamp", {{"sec", 0}, {"nanosec", 0}}}, {"frame_id", frame_id}}},
          {"joint_names", joint_names},
          {"points", points}};
}

std::string joint_trajectory_to_yaml(const std::vector<std::string>& joint_names, const TimedTrajectory& timed,
                                     const std::string& frame_id) {
  std::ostringstream text;
  text << "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: " << nlohmann::json(frame_id).dump() << "\njoint_names:\n";
  for (const std::string& name : joint_names) text << "- " << nlohmann::json(name).dump() << "\n";
  text << "points:\n";
  for (const TimedSample& s : timed.samples) {
    const auto [sec, nanosec] = duration_of(s.t);
    text << "- positions: " << yaml_list(s.position) << "\n  velocities: " << yaml_list(s.velocity)
         << "\n  accelerations: " << yaml_list(s.acceleration) << "\n  effort: []\n  time_from_start:\n    sec: " << sec
         << "\n    nanosec: " << nanosec << "\n";
  }
  return text.str();
}

}  // namespace coactive
