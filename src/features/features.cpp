#include "coactive/features/features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "coactive/collision/geometry.h"
#include "coactive/core/error.h"
#include "coactive/features/spectrogram.h"

namespace coactive {
namespace {

struct Entry {
  const char* name;
  const char* meaning;
  const char* unit;
  const char* computation;
};

// The per-part and whole-trajectory dimensions of phi_E, in the order they are computed.
constexpr Entry kArmPart[] = {
    {"wrist_r_max", "largest distance of the wrist from the shoulder's vertical axis", "m", "max over the part of r(wrist)"},
    {"wrist_r_min", "smallest distance of the wrist from the shoulder's vertical axis", "m", "min over the part of r(wrist)"},
    {"wrist_theta_max", "largest azimuth of the wrist about the shoulder", "rad", "max over the part of theta(wrist)"},
    {"wrist_theta_min", "smallest azimuth of the wrist about the shoulder", "rad", "min over the part of theta(wrist)"},
    {"wrist_z_max", "highest wrist above the shoulder", "m", "max over the part of z(wrist)"},
    {"wrist_z_min", "lowest wrist above the shoulder", "m", "min over the part of z(wrist)"},
    {"elbow_r_at_tool_r_max", "elbow r where the tool is farthest from the shoulder axis", "m",
     "r(elbow) at the time sample of the part with the largest r(tool)"},
    {"elbow_theta_at_tool_theta_max", "elbow azimuth where the tool's azimuth is largest", "rad",
     "theta(elbow) at the time sample of the part with the largest theta(tool)"},
    {"elbow_z_at_tool_z_max", "elbow height where the tool is highest", "m",
     "z(elbow) at the time sample of the part with the largest z(tool)"},
};
constexpr Entry kObjectPart[] = {
    {"cos_max_tilt", "cosine of the largest angle between the object's z axis and its z axis at the goal", "1",
     "cos(max over the part of angle(z_object, z_object at the last waypoint))"},
    {"x_psd_low", "oscillation of the object along x, low band", "m^2", "mean spectrogram power of x, bins 1..w/4"},
    {"x_psd_high", "oscillation of the object along x, high band", "m^2", "mean spectrogram power of x, bins w/4+1..w/2"},
    {"y_psd_low", "oscillation of the object along y, low band", "m^2", "mean spectrogram power of y, bins 1..w/4"},
    {"y_psd_high", "oscillation of the object along y, high band", "m^2", "mean spectrogram power of y, bins w/4+1..w/2"},
    {"z_psd_low", "oscillation of the object along z, low band", "m^2", "mean spectrogram power of z, bins 1..w/4"},
    {"z_psd_high", "oscillation of the object along z, high band", "m^2", "mean spectrogram power of z, bins w/4+1..w/2"},
    {"tilt_psd_low", "oscillation of the tilt angle, low band", "rad^2", "mean spectrogram power of the tilt, bins 1..w/4"},
    {"tilt_psd_high", "oscillation of the tilt angle, high band", "rad^2",
     "mean spectrogram power of the tilt, bins w/4+1..w/2"},
};
constexpr Entry kObjectWhole = {"max_tilt", "largest angle between the object's z axis and its z axis at the goal",
                                "rad", "max over all time samples of angle(z_object, z_object at the last waypoint)"};
constexpr Entry kEnvironmentPart[] = {
    {"vertical_min", "smallest gap between the object and the surface below it", "m",
     "min over the part of Clearance::vertical, capped"},
    {"horizontal_min", "smallest distance to a surface beside the object", "m",
     "min over the part of Clearance::horizontal, capped"},
    {"table_min", "smallest distance to the table", "m", "min over the part of Clearance::table, capped"},
    {"goal_min", "smallest distance of the object to its goal position", "m", "min over the part of |p - p_goal|"},
};
constexpr Entry kEnvironmentWhole[] = {
    {"horizontal_mean", "mean distance to surfaces beside the object", "m", "mean over all time samples of Clearance::horizontal, capped"},
    {"vertical_mean", "mean gap to the surface below", "m", "mean over all time samples of Clearance::vertical, capped"},
};
constexpr const char* kOoNames[] = {"dx", "dy", "dz", "below"};

/// First sample of part p (0, 1, 2; 3 gives n): sample i belongs to part floor(3 i / n), equal
/// thirds in time since the samples are evenly spaced in time (time_uniform).
std::size_t part_begin(int p, std::size_t n) { return (static_cast<std::size_t>(p) * n + 2) / 3; }

double tilt(const Pose& object, const Eigen::Vector3d& goal_axis) {
  return std::acos(std::clamp(object.linear().col(2).dot(goal_axis), -1.0, 1.0));
}

}  // namespace

std::size_t object_feature_count(const AttributeVocabulary& vocabulary) { return 4 * vocabulary.size() * vocabulary.size(); }

Eigen::Vector3d cylindrical(const Eigen::Vector3d& point, const Eigen::Vector3d& origin, const Eigen::Matrix3d& frame) {
  const Eigen::Vector3d local = frame.transpose() * (point - origin);
  return {std::hypot(local.x(), local.y()), std::atan2(local.y(), local.x()), local.z()};
}

std::vector<FeatureInfo> feature_table(const AttributeVocabulary& vocabulary) {
  std::vector<FeatureInfo> table;
  auto add = [&](std::string group, int part, std::string name, std::string meaning, std::string unit, std::string how) {
    table.push_back({table.size(), std::move(group), part, std::move(name), std::move(meaning), std::move(unit), std::move(how)});
  };
  const auto& names = vocabulary.names();
  const char* oo_meaning[] = {"x projection of the nearest-point vector", "y projection of the nearest-point vector",
                              "z projection of the nearest-point vector", "the object lies below the held object"};
  for (std::size_t p = 0; p < names.size(); ++p)
    for (std::size_t q = 0; q < names.size(); ++q)
      for (int f = 0; f < 4; ++f)
        add("object-object", -1, "oo." + names[p] + "-" + names[q] + "." + kOoNames[f],
            std::string(oo_meaning[f]) + ", summed over edges to '" + names[p] + "' objects while holding a '" + names[q] +
                "' object",
            f < 3 ? "m" : "count",
            "sum over edges (y_j, o_k) with l_k^" + names[p] + " l^" + names[q] + " = 1 of phi_oo[" + std::to_string(f) + "]");
  for (int part = 0; part < 3; ++part)
    for (const Entry& e : kArmPart)
      add("arm", part, "arm.p" + std::to_string(part) + "." + e.name, e.meaning, e.unit, e.computation);
  for (int part = 0; part < 3; ++part)
    for (const Entry& e : kObjectPart)
      add("object", part, "object.p" + std::to_string(part) + "." + e.name, e.meaning, e.unit, e.computation);
  add("object", -1, std::string("object.") + kObjectWhole.name, kObjectWhole.meaning, kObjectWhole.unit, kObjectWhole.computation);
  for (int part = 0; part < 3; ++part)
    for (const Entry& e : kEnvironmentPart)
      add("object-environment", part, "env.p" + std::to_string(part) + "." + e.name, e.meaning, e.unit, e.computation);
  for (const Entry& e : kEnvironmentWhole)
    add("object-environment", -1, std::string("env.") + e.name, e.meaning, e.unit, e.computation);
  for (int third = 0; third < 3; ++third)
    for (const char* band : {"low", "high"})
      add("object-environment", third, "env.vertical_psd.t" + std::to_string(third) + "." + band,
          std::string("change of the vertical gap to the surface below, ") + band + " band, third " + std::to_string(third) +
              " of the trajectory",
          "m^2",
          std::string("mean power of the whole-trajectory spectrogram of Clearance::vertical (capped) over the frames of "
                      "the third and the ") +
              band + " bins");
  return table;
}

WaypointGeometry waypoint_geometry(const CollisionWorld& world, const Pose& object_pose, const FeatureOptions& options,
                                   CollisionWorkspace& workspace) {
  const Scene& scene = world.scene();
  const AttributeMask held = scene.manipulated.attributes;
  const bool mesh_held = std::holds_alternative<Mesh>(scene.manipulated.shape);
  const Eigen::AlignedBox3d bounds = world_bounds(scene.manipulated.shape, object_pose);
  // An object with attributes is skipped when the bounds alone show it is farther than
  // edge_distance and not below: its exact distance could not make an edge.
  std::vector<bool> wanted(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& object = scene.objects[k];
    wanted[k] = object.surface || (held != 0 && object.attributes != 0);
    if (!wanted[k] || object.surface || mesh_held) continue;
    const Eigen::AlignedBox3d& other = world.object_bounds(k);
    const Eigen::Vector3d gap =
        (other.min() - bounds.max()).cwiseMax(bounds.min() - other.max()).cwiseMax(Eigen::Vector3d::Zero());
    const bool maybe_below =
        gap.x() == 0.0 && gap.y() == 0.0 && other.max().z() <= bounds.min().z() + world.options().contact_tolerance;
    if (!maybe_below && gap.norm() >= options.edge_distance) wanted[k] = false;
  }
  WaypointGeometry geometry;
  geometry.distances = world.object_distances(object_pose, workspace, &wanted);
  geometry.clearance = world.clearance(object_pose, workspace, &geometry.distances);
  return geometry;
}

namespace {

/// The quantities phi_E is computed from, at each waypoint or each instant of a time-uniform
/// resampling: the held object's position, its tilt from its goal axis, the capped clearances
/// and the distance to the goal; the wrist, elbow and tool relative to the shoulder in the arm
/// base's axes (Cartesian at the waypoints, cylindrical once resampled).
struct WaypointSignals {
  explicit WaypointSignals(std::size_t n)
      : x(n), y(n), z(n), tilts(n), vertical(n), horizontal(n), table(n), goal(n), wrist(n), elbow(n), tool(n) {}
  std::vector<double> x, y, z, tilts, vertical, horizontal, table, goal;
  std::vector<Eigen::Vector3d> wrist, elbow, tool;
};

/// Object-object graph (phi_O): the edges of one waypoint to near objects and to objects below,
/// added to the blocks of their attribute pairs.
void add_object_edges(const Scene& scene, const std::vector<ObjectDistance>& distances, const FeatureOptions& options,
                      Eigen::VectorXd& phi) {
  const std::size_t m = scene.vocabulary.size();
  const AttributeMask held = scene.manipulated.attributes;
  for (const ObjectDistance& d : distances) {
    if (!(d.distance < options.edge_distance) && !d.below) continue;
    const AttributeMask other = scene.objects[d.object].attributes;
    if (other == 0) continue;
    const Eigen::Vector3d v = d.vector();
    const double edge[4] = {v.x(), v.y(), v.z(), d.below ? 1.0 : 0.0};
    for (std::size_t pa = 0; pa < m; ++pa) {
      if (!(other & (AttributeMask{1} << pa))) continue;
      for (std::size_t qa = 0; qa < m; ++qa) {
        if (!(held & (AttributeMask{1} << qa))) continue;
        const std::size_t block = 4 * (pa * m + qa);
        for (int f = 0; f < 4; ++f) phi[static_cast<Eigen::Index>(block + static_cast<std::size_t>(f))] += edge[f];
      }
    }
  }
}

/// The per-waypoint quantities of the trajectory, with phi_O added to `phi` on the way. One
/// distance query per waypoint and object that matters: objects with attributes (phi_O, when
/// the held object has some) and surfaces (clearances).
WaypointSignals waypoint_signals(const CollisionWorld& world, const Trajectory& trajectory,
                                 const FeatureOptions& options, CollisionWorkspace& workspace, Eigen::VectorXd& phi) {
  const Scene& scene = world.scene();
  const std::size_t n = trajectory.waypoints.size();
  const Eigen::Matrix3d base = world.robot().chain_base_pose().linear();
  const Eigen::Vector3d goal_axis = trajectory.waypoints.back().object.linear().col(2);
  auto cap = [&](double d) { return std::min(d, options.distance_cap); };
  WaypointSignals s(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Waypoint& w = trajectory.waypoints[i];
    const Eigen::Vector3d p = w.object.translation();
    s.x[i] = p.x();
    s.y[i] = p.y();
    s.z[i] = p.z();
    s.tilts[i] = tilt(w.object, goal_axis);
    s.wrist[i] = base.transpose() * (w.wrist - w.shoulder);
    s.elbow[i] = base.transpose() * (w.elbow - w.shoulder);
    s.tool[i] = base.transpose() * (w.tool.translation() - w.shoulder);
    const WaypointGeometry geometry = waypoint_geometry(world, w.object, options, workspace);
    const Clearance& c = geometry.clearance;
    s.vertical[i] = cap(c.vertical);
    s.horizontal[i] = cap(c.horizontal);
    s.table[i] = cap(c.table);
    if (scene.manipulated.attributes == 0) continue;
    add_object_edges(scene, geometry.distances, options, phi);
  }
  return s;
}

/// The quantities at `count` instants evenly spaced in time from the first waypoint's time to
/// the last's, each interpolated linearly in time between the waypoints around it (by waypoint
/// index when the trajectory has no duration); the distance to the goal from the interpolated
/// position, the arm's points in cylindrical coordinates once interpolated (an azimuth is not
/// interpolated across its wrap).
WaypointSignals time_uniform(const WaypointSignals& at, const Trajectory& trajectory, const Eigen::Vector3d& goal,
                             std::size_t count) {
  const std::size_t n = trajectory.waypoints.size();
  std::vector<double> times(n);
  for (std::size_t i = 0; i < n; ++i) times[i] = trajectory.waypoints[i].t;
  if (!(times.back() > times.front()))
    for (std::size_t i = 0; i < n; ++i) times[i] = static_cast<double>(i);
  WaypointSignals out(count);
  std::size_t i = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double f_time = static_cast<double>(k) / static_cast<double>(count - 1);
    const double time = k + 1 == count ? times.back() : times.front() + (times.back() - times.front()) * f_time;
    while (i + 2 < n && times[i + 1] <= time) ++i;
    const std::size_t j = std::min(i + 1, n - 1);  // a single waypoint: itself throughout
    const double span = times[j] - times[i];
    const double f = span > 0.0 ? std::clamp((time - times[i]) / span, 0.0, 1.0) : 1.0;
    auto mix = [&](const auto& v) { return (1.0 - f) * v[i] + f * v[j]; };
    out.x[k] = mix(at.x);
    out.y[k] = mix(at.y);
    out.z[k] = mix(at.z);
    out.tilts[k] = mix(at.tilts);
    out.vertical[k] = mix(at.vertical);
    out.horizontal[k] = mix(at.horizontal);
    out.table[k] = mix(at.table);
    out.goal[k] = (Eigen::Vector3d(out.x[k], out.y[k], out.z[k]) - goal).norm();
    // The points are already relative to the shoulder, in the arm base's axes.
    out.wrist[k] = cylindrical(mix(at.wrist), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    out.elbow[k] = cylindrical(mix(at.elbow), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    out.tool[k] = cylindrical(mix(at.tool), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  }
  return out;
}

/// The samples [begin, end) of part p of n.
std::pair<std::size_t, std::size_t> part_range(int p, std::size_t n) {
  return {part_begin(p, n), part_begin(p + 1, n)};
}

/// The arm's dimensions of phi_E per part (kArmPart), from entry k on.
void add_arm_features(const WaypointSignals& s, std::size_t n, Eigen::VectorXd& phi, Eigen::Index& k) {
  for (int p = 0; p < 3; ++p) {
    const auto [b, e] = part_range(p, n);
    Eigen::Vector3d hi = s.wrist[b], lo = s.wrist[b];
    std::size_t arg[3] = {b, b, b};
    for (std::size_t i = b; i < e; ++i) {
      hi = hi.cwiseMax(s.wrist[i]);
      lo = lo.cwiseMin(s.wrist[i]);
      for (int c = 0; c < 3; ++c)
        if (s.tool[i][c] > s.tool[arg[c]][c]) arg[c] = i;
    }
    for (int c = 0; c < 3; ++c) {
      phi[k++] = hi[c];
      phi[k++] = lo[c];
    }
    for (int c = 0; c < 3; ++c) phi[k++] = s.elbow[arg[c]][c];
  }
}

/// The held object's dimensions of phi_E: per part (kObjectPart), then the whole (kObjectWhole).
void add_object_features(const WaypointSignals& s, std::size_t n, const FeatureOptions& options, Eigen::VectorXd& phi,
                         Eigen::Index& k) {
  double max_tilt = 0.0;
  for (int p = 0; p < 3; ++p) {
    const auto [b, e] = part_range(p, n);
    double part_tilt = 0.0;
    for (std::size_t i = b; i < e; ++i) part_tilt = std::max(part_tilt, s.tilts[i]);
    max_tilt = std::max(max_tilt, part_tilt);
    phi[k++] = std::cos(part_tilt);
    for (const std::vector<double>* signal : {&s.x, &s.y, &s.z, &s.tilts}) {
      const std::vector<double> piece(signal->begin() + static_cast<long>(b), signal->begin() + static_cast<long>(e));
      const Eigen::MatrixXd spectra = spectrogram(piece, options.part_window, options.part_hop);
      const Eigen::Vector2d power = band_power(spectra, 0, spectra.rows());
      phi[k++] = power[0];
      phi[k++] = power[1];
    }
  }
  phi[k++] = max_tilt;
}

/// The object-environment dimensions of phi_E: per part (kEnvironmentPart), the whole
/// (kEnvironmentWhole), then the vertical gap's spectrogram by thirds.
void add_environment_features(const WaypointSignals& s, std::size_t n, const FeatureOptions& options,
                              Eigen::VectorXd& phi, Eigen::Index& k) {
  for (int p = 0; p < 3; ++p) {
    const auto [b, e] = part_range(p, n);
    double v = options.distance_cap, h = options.distance_cap, t = options.distance_cap, g = std::numeric_limits<double>::infinity();
    for (std::size_t i = b; i < e; ++i) {
      v = std::min(v, s.vertical[i]);
      h = std::min(h, s.horizontal[i]);
      t = std::min(t, s.table[i]);
      g = std::min(g, s.goal[i]);
    }
    phi[k++] = v;
    phi[k++] = h;
    phi[k++] = t;
    phi[k++] = g;
  }
  double h_sum = 0.0, v_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    h_sum += s.horizontal[i];
    v_sum += s.vertical[i];
  }
  phi[k++] = h_sum / static_cast<double>(n);
  phi[k++] = v_sum / static_cast<double>(n);
  const Eigen::MatrixXd spectra = spectrogram(s.vertical, options.vertical_window, options.vertical_hop);
  for (int third = 0; third < 3; ++third) {
    const Eigen::Index rows = spectra.rows();
    const Eigen::Index begin = third * rows / 3, end = std::max(begin + 1, (third + 1) * rows / 3);
    const Eigen::Vector2d power = band_power(spectra, std::min(begin, rows - 1), std::min(end, rows));
    phi[k++] = power[0];
    phi[k++] = power[1];
  }
}

}  // namespace

Eigen::VectorXd trajectory_features(const CollisionWorld& world, const Trajectory& trajectory,
                                    const FeatureOptions& options, CollisionWorkspace& workspace) {
  const Scene& scene = world.scene();
  const std::size_t n = options.time_samples;
  if (n < 3) throw InputError("", "time_samples", "must be at least 3");
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(
      static_cast<Eigen::Index>(object_feature_count(scene.vocabulary) + kEnvironmentFeatureCount));
  const WaypointSignals signals = time_uniform(waypoint_signals(world, trajectory, options, workspace, phi), trajectory,
                                               scene.manipulated.goal.translation(), n);
  // phi_E, in the order of feature_table().
  Eigen::Index k = static_cast<Eigen::Index>(object_feature_count(scene.vocabulary));
  add_arm_features(signals, n, phi, k);
  add_object_features(signals, n, options, phi, k);
  add_environment_features(signals, n, options, phi, k);
  return phi;
}

Eigen::MatrixXd candidate_features(const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                                   const FeatureOptions& options, std::size_t threads) {
  const std::size_t dims = object_feature_count(world.scene().vocabulary) + kEnvironmentFeatureCount;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(trajectories.size()), static_cast<Eigen::Index>(dims));
  const std::size_t workers = threads > 0 ? threads : static_cast<std::size_t>(tbb::info::default_concurrency());
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, workers);
  tbb::task_arena arena(static_cast<int>(workers));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, trajectories.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
      CollisionWorkspace workspace = world.make_workspace();
      for (std::size_t i = r.begin(); i < r.end(); ++i)
        out.row(static_cast<Eigen::Index>(i)) = trajectory_features(world, trajectories[i], options, workspace).transpose();
    }, tbb::simple_partitioner());
  });
  return out;
}

}  // namespace coactive
