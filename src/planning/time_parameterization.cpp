// Executable trajectories: a spline through the waypoints timed by reachability analysis
// (docs/planning.md, *Executable trajectories*).
#include "coactive/planning/time_parameterization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "coactive/core/error.h"

namespace coactive {

namespace {

/// A natural cubic spline per joint through knots (s_k, q_k).
struct Spline {
  std::vector<double> s;                 // knots
  std::vector<Eigen::VectorXd> q, m;     // values and second derivatives at the knots

  Spline(std::vector<double> knots, std::vector<Eigen::VectorXd> values) : s(std::move(knots)), q(std::move(values)) {
    const std::size_t n = s.size();
    const Eigen::Index dof = q.front().size();
    m.assign(n, Eigen::VectorXd::Zero(dof));
    if (n < 3) return;
    // Tridiagonal system for the interior second derivatives (Thomas algorithm).
    std::vector<double> diag(n, 0.0), upper(n, 0.0);
    std::vector<Eigen::VectorXd> rhs(n, Eigen::VectorXd::Zero(dof));
    for (std::size_t k = 1; k + 1 < n; ++k) {
      const double h0 = s[k] - s[k - 1], h1 = s[k + 1] - s[k];
      diag[k] = (h0 + h1) / 3.0;
      upper[k] = h1 / 6.0;
      rhs[k] = (q[k + 1] - q[k]) / h1 - (q[k] - q[k - 1]) / h0;
    }
    // Forward elimination on rows 1 .. n-2 (the sub-diagonal of row k is h0 / 6).
    for (std::size_t k = 2; k + 1 < n; ++k) {
      const double lower = (s[k] - s[k - 1]) / 6.0;
      const double factor = lower / diag[k - 1];
      diag[k] -= factor * upper[k - 1];
      rhs[k] -= factor * rhs[k - 1];
    }
    for (std::size_t k = n - 2; k >= 1; --k) {
      m[k] = rhs[k];
      if (k + 2 < n) m[k] -= upper[k] * m[k + 1];
      m[k] /= diag[k];
      if (k == 1) break;
    }
  }

  std::size_t interval(double at) const {
    const auto it = std::upper_bound(s.begin(), s.end(), at);
    const std::size_t k = it == s.begin() ? 0 : static_cast<std::size_t>(it - s.begin()) - 1;
    return std::min(k, s.size() - 2);
  }
  /// Value, first and second derivative at `at`.
  void evaluate(double at, Eigen::VectorXd& value, Eigen::VectorXd& first, Eigen::VectorXd& second) const {
    const std::size_t k = interval(at);
    const double h = s[k + 1] - s[k];
    const double a = (s[k + 1] - at) / h, b = (at - s[k]) / h;
    value = a * q[k] + b * q[k + 1] + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * (h * h / 6.0);
    first = (q[k + 1] - q[k]) / h + ((1.0 - 3.0 * a * a) * m[k] + (3.0 * b * b - 1.0) * m[k + 1]) * (h / 6.0);
    second = a * m[k] + b * m[k + 1];
  }
};

/// The largest x = sdot^2 at grid point i such that some u keeps the acceleration limits at i
/// and x + 2 delta u lies in [0, next]: a two-variable linear program over rows a x + b u <= c.
/// The interval's u also holds at its far end, where x = x_i + 2 delta u (`e1`, `e2`: the path
/// derivatives there): TOPP-RA's first-order interpolation of the constraints, which keeps the
/// limits between grid points far better than imposing them at the near end alone.
/// Rows with b = 0 bound x; the others bound u from above (b > 0) or below (b < 0) by lines in
/// x, so the u left at x is an interval of width h(x) = (lowest upper line) - (highest lower
/// line), a concave function. The answer is the largest x within the x bounds where h(x) >= 0:
/// from the upper bound, each step goes to where the two lines active at x cross (Newton's step
/// on the piecewise linear h, which from the right never passes the answer), a few steps at
/// most, each linear in the rows.
double controllable_max(const Eigen::VectorXd& d1, const Eigen::VectorXd& d2, const Eigen::VectorXd& e1,
                        const Eigen::VectorXd& e2, const Eigen::VectorXd& acceleration, double velocity_max, double delta,
                        double next) {
  struct Row {
    double a, b, c;
  };
  auto for_each_row = [&](auto&& f) {
    f(Row{1.0, 2.0 * delta, next});   // x + 2 delta u <= next
    f(Row{-1.0, -2.0 * delta, 0.0});  // x + 2 delta u >= 0
    for (Eigen::Index j = 0; j < d1.size(); ++j) {
      const double far_u = e1[j] + 2.0 * delta * e2[j];
      f(Row{d2[j], d1[j], acceleration[j]});
      f(Row{-d2[j], -d1[j], acceleration[j]});
      f(Row{e2[j], far_u, acceleration[j]});
      f(Row{-e2[j], -far_u, acceleration[j]});
    }
  };
  double x_lo = 0.0, x_hi = velocity_max;
  for_each_row([&](const Row& r) {
    if (r.b != 0.0) return;
    if (r.a > 0.0) x_hi = std::min(x_hi, r.c / r.a);
    if (r.a < 0.0) x_lo = std::max(x_lo, r.c / r.a);
    if (r.a == 0.0 && r.c < 0.0) x_hi = -1.0;  // 0 <= c fails: nothing is feasible
  });
  if (!(x_hi >= x_lo)) return 0.0;
  double x = x_hi;
  for (int step = 0; step < 200; ++step) {
    Row upper{0, 0, 0}, lower{0, 0, 0};
    double u_max = std::numeric_limits<double>::infinity(), u_min = -std::numeric_limits<double>::infinity();
    for_each_row([&](const Row& r) {
      if (r.b == 0.0) return;
      const double u = (r.c - r.a * x) / r.b;
      if (r.b > 0.0 && u < u_max) u_max = u, upper = r;
      if (r.b < 0.0 && u > u_min) u_min = u, lower = r;
    });
    if (u_max - u_min >= -1e-12 * (1.0 + std::abs(u_max) + std::abs(u_min))) return std::min(x, velocity_max);
    // Where the two active lines cross; to the right of x (or parallel) nothing is feasible.
    const double det = upper.a * lower.b - upper.b * lower.a;
    if (det == 0.0) return 0.0;
    const double crossing = (upper.c * lower.b - upper.b * lower.c) / det;
    if (!(crossing < x) || crossing < x_lo) return 0.0;
    x = crossing;
  }
  return 0.0;
}

/// Samples of the timed path every `period` seconds of the scaled time (t' = scale t), written
/// into `out` (its vectors reused from an earlier call: this runs once per slowdown).
void sample_path(const Spline& spline, const std::vector<double>& grid, const std::vector<double>& x,
                 const std::vector<double>& times, double period, double scale, std::vector<TimedSample>& out) {
  const double duration = times.back() * scale;
  const auto count = static_cast<std::size_t>(std::ceil(duration / period - 1e-9));
  out.resize(count + 1);
  Eigen::VectorXd q, d1, d2;
  std::size_t i = 0;
  for (std::size_t k = 0; k <= count; ++k) {
    const double t_scaled = std::min(static_cast<double>(k) * period, duration);
    const double t = t_scaled / scale;
    while (i + 2 < times.size() && times[i + 1] < t) ++i;
    const double delta = grid[i + 1] - grid[i];
    const double u = (x[i + 1] - x[i]) / (2.0 * delta);
    const double tau = std::clamp(t - times[i], 0.0, times[i + 1] - times[i]);
    const double sdot0 = std::sqrt(std::max(0.0, x[i]));
    const double s = std::min(grid[i] + sdot0 * tau + 0.5 * u * tau * tau, grid[i + 1]);
    const double sdot = std::max(0.0, sdot0 + u * tau);
    spline.evaluate(s, q, d1, d2);
    TimedSample& sample = out[k];
    sample.t = t_scaled;
    sample.position = q;
    sample.velocity = d1 * (sdot / scale);
    sample.acceleration = (d1 * u + d2 * (sdot * sdot)) / (scale * scale);
    sample.path = s;
  }
  out.front().velocity.setZero();
  out.back().velocity.setZero();
}

}  // namespace

JointLimits joint_limits(const RobotModel& robot, const TimeParameterizationOptions& options) {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError("", field, "must be a positive number");
  };
  positive(options.default_velocity, "--default-velocity");
  positive(options.acceleration, "--max-acceleration");
  positive(options.velocity_scale, "--velocity-scale");
  positive(options.acceleration_scale, "--acceleration-scale");
  positive(options.joint_speed, "--joint-speed");
  if (options.velocity_scale > 1.0) throw InputError("", "--velocity-scale", "must be at most 1");
  if (options.acceleration_scale > 1.0) throw InputError("", "--acceleration-scale", "must be at most 1");
  JointLimits limits;
  const auto n = static_cast<Eigen::Index>(robot.dof());
  limits.velocity.resize(n);
  limits.acceleration.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const ChainJoint& joint = robot.joints()[static_cast<std::size_t>(j)];
    limits.velocity[j] = (joint.velocity > 0.0 ? joint.velocity : options.default_velocity) * options.velocity_scale;
    limits.acceleration[j] = (joint.acceleration > 0.0 ? joint.acceleration : options.acceleration) * options.acceleration_scale;
  }
  limits.joint_speed = options.joint_speed;
  return limits;
}

void check_timing_options(const RobotModel& robot, const TimeParameterizationOptions& options) {
  joint_limits(robot, options);
  if (!(options.sample_period > 0.0) || !std::isfinite(options.sample_period))
    throw InputError("", "--sample-period", "must be a positive number");
}

TimedTrajectory time_parameterize(const std::vector<Eigen::VectorXd>& waypoints, const JointLimits& limits,
                                  const TimeParameterizationOptions& options, const std::vector<bool>& continuous) {
  if (waypoints.empty()) throw InputError("", "waypoints", "a path needs at least one configuration");
  const Eigen::Index dof = limits.velocity.size();
  if (!(options.sample_period > 0.0) || !std::isfinite(options.sample_period))
    throw InputError("", "--sample-period", "must be a positive number");
  // Unwrap continuous joints, drop repeated configurations (`merged`: each waypoint's index
  // in the path).
  std::vector<Eigen::VectorXd> path;
  std::vector<std::size_t> merged;
  merged.reserve(waypoints.size());
  for (const Eigen::VectorXd& w : waypoints) {
    if (w.size() != dof || !w.allFinite()) throw InputError("", "waypoints", "every configuration needs " + std::to_string(dof) + " finite values");
    const Eigen::VectorXd q = path.empty() ? w : nearest_turns(w, path.back(), continuous);
    if (path.empty() || (q - path.back()).norm() > 1e-12) path.push_back(q);
    merged.push_back(path.size() - 1);
  }
  TimedTrajectory out;
  if (path.size() == 1) {
    out.samples.push_back({0.0, path.front(), Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof), 0.0});
    out.waypoints.assign(waypoints.size(), out.samples.front());
    return out;
  }
  std::vector<double> knots = {0.0};
  for (std::size_t k = 1; k < path.size(); ++k) knots.push_back(knots.back() + (path[k] - path[k - 1]).norm());
  const Spline spline(knots, path);

  // The grid along the path and the path derivatives there.
  const std::size_t per = std::max<std::size_t>(1, options.grid_per_segment);
  std::vector<double> grid;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
    for (std::size_t g = 0; g < per; ++g) grid.push_back(knots[k] + (knots[k + 1] - knots[k]) * static_cast<double>(g) / static_cast<double>(per));
  grid.push_back(knots.back());
  const std::size_t n = grid.size();
  std::vector<Eigen::VectorXd> d1(n), d2(n);
  std::vector<double> velocity_max(n);
  Eigen::VectorXd value;
  for (std::size_t i = 0; i < n; ++i) {
    spline.evaluate(grid[i], value, d1[i], d2[i]);
    double v = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < dof; ++j)
      if (std::abs(d1[i][j]) > 1e-12) v = std::min(v, std::pow(limits.velocity[j] / std::abs(d1[i][j]), 2));
    if (d1[i].norm() > 1e-12) v = std::min(v, std::pow(limits.joint_speed / d1[i].norm(), 2));
    velocity_max[i] = std::isfinite(v) ? v : 1e12;
  }
  // Backward pass: the controllable sets [0, hi_i], ending at rest.
  std::vector<double> hi(n, 0.0);
  for (std::size_t i = n - 1; i-- > 0;)
    hi[i] = controllable_max(d1[i], d2[i], d1[i + 1], d2[i + 1], limits.acceleration, velocity_max[i], grid[i + 1] - grid[i],
                             hi[i + 1]);
  hi.front() = 0.0;  // starting at rest
  // Forward pass: the largest acceleration along the path that stays controllable.
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double delta = grid[i + 1] - grid[i];
    double u_max = (hi[i + 1] - x[i]) / (2.0 * delta), u_min = -x[i] / (2.0 * delta);
    for (Eigen::Index j = 0; j < dof; ++j)
      for (const bool far : {false, true}) {  // the acceleration at both ends of the interval
        const double a = far ? d1[i + 1][j] + 2.0 * delta * d2[i + 1][j] : d1[i][j];
        const double rest = (far ? d2[i + 1][j] : d2[i][j]) * x[i], limit = limits.acceleration[j];
        if (std::abs(a) < 1e-12) continue;
        const double bound_a = (limit - rest) / a, bound_b = (-limit - rest) / a;
        u_max = std::min(u_max, std::max(bound_a, bound_b));
        u_min = std::max(u_min, std::min(bound_a, bound_b));
      }
    const double u = std::max(u_min, u_max);
    x[i + 1] = std::clamp(x[i] + 2.0 * delta * u, 0.0, hi[i + 1]);
  }
  x.back() = 0.0;
  std::vector<double> times(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double speed = std::sqrt(x[i]) + std::sqrt(x[i + 1]);
    times[i + 1] = times[i] + (speed > 0.0 ? 2.0 * (grid[i + 1] - grid[i]) / speed : 0.0);
  }
  // A bound before sampling: a path the limits make last beyond kMaxTrajectoryDuration (scales
  // near 0, say) is not a motion to send, and its samples would not fit in memory.
  if (!(times.back() <= kMaxTrajectoryDuration)) {
    std::ostringstream text;
    text << "timed within these limits the path lasts " << times.back() << " s, beyond " << kMaxTrajectoryDuration
         << " s: raise the velocity and acceleration limits or their scales";
    throw InputError("", "--velocity-scale", text.str());
  }
  if (times.back() / options.sample_period > 1e7)
    throw InputError("", "--sample-period", "more than 10 million samples for the path: give a longer period");
  // Sampled, checked, and slowed down uniformly where a sample exceeds a limit (the limits
  // hold at the grid points; between them the path's curvature changes).
  double scale = 1.0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    sample_path(spline, grid, x, times, options.sample_period, scale, out.samples);
    out.duration = out.samples.back().t;
    out.time_scale = scale;
    const LimitCheck check = check_limits(out, limits);
    const double worst = std::max({check.velocity_ratio, check.reported_velocity_ratio, check.joint_speed_ratio,
                                   std::sqrt(check.acceleration_ratio), std::sqrt(check.reported_acceleration_ratio)});
    if (worst <= 1.0) break;
    scale *= worst * 1.002;
  }
  // The state where the path passes each waypoint: its knot is grid point k * per, where the
  // acceleration is the one of the interval ahead (behind, at the end).
  std::vector<TimedSample> at_knots;
  at_knots.reserve(path.size());
  for (std::size_t k = 0; k < path.size(); ++k) {
    const std::size_t g = k * per;
    const std::size_t ahead = g + 1 < n ? g : g - 1;
    const double u = (x[ahead + 1] - x[ahead]) / (2.0 * (grid[ahead + 1] - grid[ahead]));
    at_knots.push_back({times[g] * scale, path[k], d1[g] * (std::sqrt(std::max(0.0, x[g])) / scale),
                        (d1[g] * u + d2[g] * x[g]) / (scale * scale), grid[g]});
  }
  out.waypoints.reserve(waypoints.size());
  for (const std::size_t k : merged) out.waypoints.push_back(at_knots[k]);
  return out;
}

TimedTrajectory time_parameterize(const Trajectory& trajectory, const RobotModel& robot,
                                  const TimeParameterizationOptions& options) {
  std::vector<bool> continuous;
  for (const ChainJoint& j : robot.joints()) continuous.push_back(j.continuous());
  const JointLimits limits = joint_limits(robot, options);
  // The polyline that was checked for collisions, unwrapped as time_parameterize unwraps it.
  std::vector<Eigen::VectorXd> path;
  std::vector<double> length;
  std::vector<std::size_t> merged;  // each waypoint's index in the path
  for (const Eigen::VectorXd& w : trajectory.configurations()) {
    const Eigen::VectorXd q = path.empty() ? w : nearest_turns(w, path.back(), continuous);
    if (path.empty() || (q - path.back()).norm() > 1e-12) {
      length.push_back(path.empty() ? 0.0 : length.back() + (q - path.back()).norm());
      path.push_back(q);
    }
    merged.push_back(path.size() - 1);
  }
  if (path.empty()) throw InputError("", "waypoints", "a path needs at least one configuration");
  std::vector<Pose> frames;  // reused: forward kinematics of every sample, twice
  Eigen::VectorXd on_line(static_cast<Eigen::Index>(robot.dof()));
  auto tool_position = [&](const Eigen::VectorXd& q) {
    robot.forward_kinematics(q, frames);
    return Eigen::Vector3d(frames.back().translation());
  };
  auto deviation = [&](const TimedTrajectory& timed) {
    double worst = 0.0;
    for (const TimedSample& sample : timed.samples) {
      const auto it = std::upper_bound(length.begin(), length.end(), sample.path);
      const std::size_t k = std::min<std::size_t>(it == length.begin() ? 0 : static_cast<std::size_t>(it - length.begin()) - 1,
                                                  path.size() > 1 ? path.size() - 2 : 0);
      on_line = path[k];
      if (path.size() > 1) {
        const double f = std::clamp((sample.path - length[k]) / (length[k + 1] - length[k]), 0.0, 1.0);
        on_line = path[k] + f * (path[k + 1] - path[k]);
      }
      const Eigen::Vector3d timed_tool = tool_position(sample.position);
      worst = std::max(worst, (timed_tool - tool_position(on_line)).norm());
    }
    return worst;
  };
  // The spline through the waypoints rounds the polyline's corners; each interval is split
  // into 2, 4, ... pieces along the polyline until the tool stays within the tolerance.
  TimedTrajectory out;
  for (std::size_t pieces = 1;; pieces *= 2) {
    std::vector<Eigen::VectorXd> knots = {path.front()};
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      for (std::size_t p = 1; p <= pieces; ++p)
        knots.push_back(path[k] + (path[k + 1] - path[k]) * (static_cast<double>(p) / static_cast<double>(pieces)));
    TimeParameterizationOptions per = options;
    per.grid_per_segment = std::max<std::size_t>(4, (options.grid_per_segment + pieces - 1) / pieces);
    out = time_parameterize(knots, limits, per, continuous);
    out.max_tool_deviation = deviation(out);
    if (out.max_tool_deviation <= options.tool_tolerance || pieces >= 16) {
      // out.waypoints holds the knots' states; waypoint p of the path is knot p * pieces.
      std::vector<TimedSample> at_waypoints;
      at_waypoints.reserve(merged.size());
      for (const std::size_t p : merged) at_waypoints.push_back(out.waypoints[p * pieces]);
      out.waypoints = std::move(at_waypoints);
      break;
    }
  }
  return out;
}

void time_trajectory(Trajectory& trajectory, const RobotModel& robot, const TimeParameterizationOptions& timing) {
  const TimedTrajectory timed = time_parameterize(trajectory, robot, timing);
  for (std::size_t i = 0; i < trajectory.waypoints.size(); ++i) {
    Waypoint& w = trajectory.waypoints[i];
    w.t = timed.waypoints[i].t;
    w.qd = timed.waypoints[i].velocity;
    w.qdd = timed.waypoints[i].acceleration;
  }
  trajectory.duration = timed.duration;
}

LimitCheck check_limits(const TimedTrajectory& timed, const JointLimits& limits) {
  // Joint by joint, without temporaries: it runs on every sample of every timing.
  LimitCheck check;
  const auto& s = timed.samples;
  const Eigen::Index dof = limits.velocity.size();
  for (const TimedSample& sample : s) {
    double speed2 = 0.0;
    for (Eigen::Index j = 0; j < dof; ++j) {
      check.reported_velocity_ratio = std::max(check.reported_velocity_ratio, std::abs(sample.velocity[j]) / limits.velocity[j]);
      check.reported_acceleration_ratio =
          std::max(check.reported_acceleration_ratio, std::abs(sample.acceleration[j]) / limits.acceleration[j]);
      speed2 += sample.velocity[j] * sample.velocity[j];
    }
    check.joint_speed_ratio = std::max(check.joint_speed_ratio, std::sqrt(speed2) / limits.joint_speed);
  }
  if (s.size() < 3) return check;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    const double dt = s[k + 1].t - s[k].t;
    if (dt <= 0.0) continue;
    double speed2 = 0.0;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double v = (s[k + 1].position[j] - s[k].position[j]) / dt;
      check.velocity_ratio = std::max(check.velocity_ratio, std::abs(v) / limits.velocity[j]);
      speed2 += v * v;
    }
    check.joint_speed_ratio = std::max(check.joint_speed_ratio, std::sqrt(speed2) / limits.joint_speed);
  }
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    const double h0 = s[k].t - s[k - 1].t, h1 = s[k + 1].t - s[k].t;
    if (h0 <= 0.0 || h1 <= 0.0) continue;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double a = 2.0 * ((s[k + 1].position[j] - s[k].position[j]) / h1 - (s[k].position[j] - s[k - 1].position[j]) / h0) /
                       (h0 + h1);
      check.acceleration_ratio = std::max(check.acceleration_ratio, std::abs(a) / limits.acceleration[j]);
    }
  }
  return check;
}

}  // namespace coactive
