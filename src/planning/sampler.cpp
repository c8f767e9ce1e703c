#include "coactive/planning/sampler.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "coactive/collision/geometry.h"
#include "coactive/core/error.h"
#include "coactive/core/random.h"
#include "coactive/robot/ik.h"

namespace coactive {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

/// A sphere the planner must keep the arm's landmarks and the held object out of: the
/// diversity methods' virtual obstacles. They never enter the final validity check.
struct VirtualSphere {
  Eigen::Vector3d centre;
  double radius;
};

/// True when one of the points lies inside one of the spheres.
bool inside_any(std::span<const VirtualSphere> spheres, std::span<const Eigen::Vector3d> points) {
  for (const VirtualSphere& sphere : spheres)
    for (const Eigen::Vector3d& p : points)
      if ((p - sphere.centre).squaredNorm() < sphere.radius * sphere.radius) return true;
  return false;
}

/// Method (d): states whose held object's z axis lies within `limit` of `up`.
struct LevelBand {
  Eigen::Vector3d up;  // the held object's z axis at the goal pose, in the world
  double limit = 0.0;  // rad
};

/// Angle between the held object's z axis, the tool frame being at `tool`, and `up`.
double held_tilt(const CollisionWorld& world, const Pose& tool, const Eigen::Vector3d& up) {
  return std::acos(std::clamp(world.held_pose(tool).linear().col(2).dot(up), -1.0, 1.0));
}

/// An upper bound of the held object's tilt from `up` along the trajectory's straight
/// joint-space segments, refined only as far as it takes to prove it at most `tolerance`.
/// A revolute joint turning by dq turns the object by at most |dq|, so along a stretch of L1
/// length s (over the joints) the tilt exceeds the larger of the tilts at its ends by at most
/// s / 2. Each segment is cut into equal pieces at most 0.01 rad long; a stretch of pieces whose
/// bound exceeds the tolerance is halved at its middle grid point (forward kinematics there),
/// down to single pieces. The result is the largest bound of the stretches kept; once a single
/// piece's bound exceeds the tolerance, that bound is returned.
double level_tilt_bound(const CollisionWorld& world, const Trajectory& trajectory, const Eigen::Vector3d& up,
                        double tolerance) {
  constexpr double kSpacing = 0.01;
  const RobotModel& robot = world.robot();
  const auto& w = trajectory.waypoints;
  std::vector<Pose> frames;
  auto tilt_of = [&](const Pose& object) { return std::acos(std::clamp(object.linear().col(2).dot(up), -1.0, 1.0)); };
  struct Stretch {
    int lo, hi;
    double tilt_lo, tilt_hi;
  };
  std::vector<Stretch> stack;
  double bound = w.empty() ? 0.0 : tilt_of(w.front().object);
  for (std::size_t i = 1; i < w.size(); ++i) {
    const Eigen::VectorXd step = w[i].q - w[i - 1].q;
    const double l1 = step.lpNorm<1>();
    const int pieces = std::max(1, static_cast<int>(std::ceil(l1 / kSpacing)));
    const double piece = l1 / pieces;
    stack.assign(1, {0, pieces, tilt_of(w[i - 1].object), tilt_of(w[i].object)});
    while (!stack.empty()) {
      const Stretch stretch = stack.back();
      stack.pop_back();
      const double stretch_bound = std::max(stretch.tilt_lo, stretch.tilt_hi) + 0.5 * piece * (stretch.hi - stretch.lo);
      if (stretch.hi - stretch.lo == 1 || stretch_bound <= tolerance) {
        bound = std::max(bound, stretch_bound);
        if (bound > tolerance) return bound;
        continue;
      }
      const int middle = (stretch.lo + stretch.hi) / 2;
      robot.forward_kinematics(w[i - 1].q + (static_cast<double>(middle) / pieces) * step, frames);
      const double tilt = tilt_of(world.held_pose(frames.back()));
      stack.push_back({middle, stretch.hi, tilt, stretch.tilt_hi});
      stack.push_back({stretch.lo, middle, stretch.tilt_lo, tilt});
    }
  }
  return bound;
}

/// Collision world + joint limits + virtual spheres (+ the level band of method (d)), counting
/// its calls (the deterministic budget).
class ArmValidityChecker : public ob::StateValidityChecker {
 public:
  ArmValidityChecker(const ob::SpaceInformationPtr& si, const CollisionWorld& world, std::vector<VirtualSphere> spheres,
                     std::optional<LevelBand> band)
      : ob::StateValidityChecker(si),
        world_(world),
        spheres_(std::move(spheres)),
        band_(std::move(band)),
        cos_limit_(band_ ? std::cos(band_->limit) : -1.0),
        workspace_(world.make_workspace()),
        q_(static_cast<Eigen::Index>(world.robot().dof())) {}

  bool isValid(const ob::State* state) const override {
    ++checks;
    const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (Eigen::Index j = 0; j < q_.size(); ++j) q_[j] = values[j];
    // The band and the virtual spheres first: they need the frames alone, which is much
    // cheaper than the collision tests (the verdict is the same in any order).
    const auto& frames = world_.compute_frames(q_, workspace_);
    if (band_ && world_.held_pose(frames.back()).linear().col(2).dot(band_->up) < cos_limit_) return false;
    if (!spheres_.empty()) {
      const RobotModel& robot = world_.robot();
      const Eigen::Vector3d points[] = {world_.held_pose(frames.back()).translation(), frames.back().translation(),
                                        frames[robot.wrist_frame()].translation(), frames[robot.elbow_frame()].translation()};
      if (inside_any(spheres_, points)) return false;
    }
    return world_.is_valid_with_frames(q_, workspace_);
  }

  mutable std::size_t checks = 0;

 private:
  const CollisionWorld& world_;
  std::vector<VirtualSphere> spheres_;
  std::optional<LevelBand> band_;
  double cos_limit_;
  mutable CollisionWorkspace workspace_;
  mutable Eigen::VectorXd q_;
};

/// OMPL's uniform sampler with its own seed (OMPL seeds every RNG from one global sequence,
/// which depends on thread timing).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// Where a level attempt's focused samples are drawn: near the straight joint-space paths
/// from the start to the attempt's goal configurations.
struct Focus {
  Eigen::VectorXd start;
  std::vector<Eigen::VectorXd> goals;
  double fraction = 0.0;  // share of the samples drawn near the paths
  double sigma = 1.0;     // standard deviation per joint
};

/// A seeded sampler that draws a share `fraction` of its uniform samples near the straight
/// paths of `focus` (docs/planning.md, *Focused samples*): a point uniform along the path to a
/// goal drawn uniformly, each joint perturbed by a normal truncated to the joint's bounds
/// (redrawn up to 16 times, then clamped). The rest are uniform within the bounds.
class FocusedSampler : public ob::RealVectorStateSampler {
 public:
  FocusedSampler(const ob::StateSpace* space, std::uint32_t seed, std::shared_ptr<const Focus> focus)
      : ob::RealVectorStateSampler(space), focus_(std::move(focus)) {
    rng_.setLocalSeed(seed);
  }

  void sampleUniform(ob::State* state) override {
    if (rng_.uniform01() >= focus_->fraction) {
      ob::RealVectorStateSampler::sampleUniform(state);
      return;
    }
    const auto last = static_cast<int>(focus_->goals.size()) - 1;
    const Eigen::VectorXd& goal = focus_->goals[static_cast<std::size_t>(rng_.uniformInt(0, last))];
    const double t = rng_.uniform01();
    const auto& bounds = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (Eigen::Index j = 0; j < goal.size(); ++j) {
      const auto k = static_cast<std::size_t>(j);
      const double mean = focus_->start[j] + t * (goal[j] - focus_->start[j]);
      double value = rng_.gaussian(mean, focus_->sigma);
      for (int redraw = 0; redraw < 16 && (value < bounds.low[k] || value > bounds.high[k]); ++redraw)
        value = rng_.gaussian(mean, focus_->sigma);
      values[j] = std::clamp(value, bounds.low[k], bounds.high[k]);
    }
  }

 private:
  std::shared_ptr<const Focus> focus_;
};

/// The sampler of an attempt with seed `seed`: focused when `focus` is given, else uniform.
std::shared_ptr<ob::RealVectorStateSampler> make_base_sampler(const ob::StateSpace* space, std::uint32_t seed,
                                                              const std::shared_ptr<const Focus>& focus) {
  if (focus) return std::make_shared<FocusedSampler>(space, seed, focus);
  return std::make_shared<SeededSampler>(space, seed);
}

/// Method (d)'s sampler: a seeded uniform sample pulled into the level band by damped least
/// squares on the held object's z axis, until its tilt is at most half the band's limit (at
/// most 12 iterations; a sample still outside is rejected by the validity checker). The
/// Jacobian is analytic: a revolute joint with world axis a turns the z axis z at a x z.
class LevelSampler : public ob::StateSampler {
 public:
  LevelSampler(const ob::StateSpace* space, std::uint32_t seed, const CollisionWorld& world, const LevelBand& band,
               const std::shared_ptr<const Focus>& focus)
      : ob::StateSampler(space),
        uniform_(make_base_sampler(space, seed, focus)),
        world_(world),
        band_(band),
        target_cos_(std::cos(0.5 * band.limit)),
        q_(static_cast<Eigen::Index>(world.robot().dof())),
        jacobian_(3, static_cast<Eigen::Index>(world.robot().dof())) {}

  void sampleUniform(ob::State* state) override {
    uniform_->sampleUniform(state);
    project(state);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    uniform_->sampleUniformNear(state, near, distance);
    project(state);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    uniform_->sampleGaussian(state, mean, std_dev);
    project(state);
  }

 private:
  void project(ob::State* state) {
    constexpr int kIterations = 12;
    constexpr double kDamping = 0.01;  // lambda^2
    constexpr double kMaxStep = 0.5;   // rad, max-norm of one update
    const RobotModel& robot = world_.robot();
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto& bounds = space_->as<ob::RealVectorStateSpace>()->getBounds();
    for (Eigen::Index j = 0; j < q_.size(); ++j) q_[j] = values[j];
    for (int iteration = 0; iteration < kIterations; ++iteration) {
      robot.forward_kinematics(q_, frames_);
      const Eigen::Vector3d z = world_.held_pose(frames_.back()).linear().col(2);
      if (z.dot(band_.up) >= target_cos_) break;
      jacobian_.setZero();
      for (std::size_t i = 0; i < robot.frames().size(); ++i) {
        const ChainFrame& frame = robot.frames()[i];
        if (frame.joint < 0 || robot.joints()[static_cast<std::size_t>(frame.joint)].type == JointType::kPrismatic)
          continue;
        jacobian_.col(frame.joint) = (frames_[i].linear() * frame.axis).cross(z);
      }
      const Eigen::Matrix3d damped = jacobian_ * jacobian_.transpose() + kDamping * Eigen::Matrix3d::Identity();
      Eigen::VectorXd step = jacobian_.transpose() * damped.ldlt().solve(Eigen::Vector3d(band_.up - z));
      const double largest = step.cwiseAbs().maxCoeff();
      if (largest > kMaxStep) step *= kMaxStep / largest;
      for (Eigen::Index j = 0; j < q_.size(); ++j)
        q_[j] = std::clamp(q_[j] + step[j], bounds.low[static_cast<std::size_t>(j)],
                           bounds.high[static_cast<std::size_t>(j)]);
    }
    for (Eigen::Index j = 0; j < q_.size(); ++j) values[j] = q_[j];
  }

  std::shared_ptr<ob::RealVectorStateSampler> uniform_;
  const CollisionWorld& world_;
  LevelBand band_;
  double target_cos_;
  Eigen::VectorXd q_;
  Eigen::Matrix3Xd jacobian_;
  std::vector<Pose> frames_;
};

// The planners keep OMPL's default nearest-neighbour structure (GNAT). GNAT picks its pivots
// with an RNG seeded from OMPL's global sequence, but its queries are exact, so the tree the
// planner grows does not depend on the pivots.
class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) { rng_.setLocalSeed(seed); }
};

class SeededRRT : public og::RRT {
 public:
  SeededRRT(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRT(si) { rng_.setLocalSeed(seed); }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

std::uint32_t seed32(Rng& rng) { return static_cast<std::uint32_t>(rng() >> 32) | 1u; }

/// The joint space without OMPL's default projection: RRT, RRTConnect and the simplifier never
/// use one, and setting it up samples 100 states to estimate the projection's extent (for a
/// level attempt, 100 projections into the band), which cost more than the rest of an
/// attempt's setup.
class JointSpace : public ob::RealVectorStateSpace {
 public:
  using ob::RealVectorStateSpace::RealVectorStateSpace;
  void registerProjections() override {}
};

/// Everything one planner call needs, owned by the thread running it.
struct PlanningContext {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  std::shared_ptr<ArmValidityChecker> checker;
};

/// Joint space bounds: the joint limits, and for continuous joints the window of width 2 pi
/// centred on the start value (a shortest motion never turns a joint further than pi).
PlanningContext make_context(const CollisionWorld& world, const Eigen::VectorXd& start, std::vector<VirtualSphere> spheres,
                             std::uint32_t seed, double resolution, const std::optional<LevelBand>& band = std::nullopt,
                             std::shared_ptr<const Focus> focus = nullptr) {
  const RobotModel& robot = world.robot();
  PlanningContext context;
  const auto dof = static_cast<unsigned int>(robot.dof());
  context.space = std::make_shared<JointSpace>(dof);
  ob::RealVectorBounds bounds(dof);
  for (unsigned int j = 0; j < dof; ++j) {
    const ChainJoint& joint = robot.joints()[j];
    bounds.setLow(j, joint.continuous() ? start[j] - std::numbers::pi : joint.lower);
    bounds.setHigh(j, joint.continuous() ? start[j] + std::numbers::pi : joint.upper);
  }
  context.space->setBounds(bounds);
  // The k-th sampler allocated (k = 1, 2, ...) has seed `seed` + 7919 k. (Numbering from 1
  // keeps the seeds, and the outputs, of the versions that set up OMPL's default projection,
  // which took the first sampler.)
  auto counter = std::make_shared<std::uint32_t>(1);
  context.space->setStateSamplerAllocator([seed, counter, band, focus, &world](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    const std::uint32_t own = seed + 7919u * (*counter)++;
    if (band) return std::make_shared<LevelSampler>(s, own, world, *band, focus);
    return make_base_sampler(s, own, focus);
  });
  context.si = std::make_shared<ob::SpaceInformation>(context.space);
  context.checker = std::make_shared<ArmValidityChecker>(context.si, world, std::move(spheres), band);
  context.si->setStateValidityChecker(context.checker);
  context.si->setStateValidityCheckingResolution(resolution / context.space->getMaximumExtent());
  context.si->setup();
  return context;
}

void to_state(const Eigen::VectorXd& q, ob::State* state) {
  auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (Eigen::Index j = 0; j < q.size(); ++j) values[j] = q[j];
}

std::vector<Eigen::VectorXd> to_configurations(const og::PathGeometric& path, std::size_t dof) {
  std::vector<Eigen::VectorXd> out;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* values = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
    out.emplace_back(Eigen::Map<const Eigen::VectorXd>(values, static_cast<Eigen::Index>(dof)));
  }
  return out;
}

/// The outcome of one attempt.
struct Attempt {
  enum class Outcome { kPlanned, kNoPath, kInvalid, kDuplicate } outcome = Outcome::kNoPath;
  Trajectory trajectory;
  bool timed_out = false;
};

struct AttemptSpec {
  std::uint64_t seed = 0;
  std::optional<std::size_t> only_goal;  // plan to this goal configuration only
  std::string planner;
  bool diversity = true;
  bool level = false;          // method (d)
  bool full_simplify = false;  // geometric baseline: shortcut to convergence, no virtual spheres
};

/// What an attempt sees of the run: the trajectories accepted before its round and, for each
/// goal configuration, the straight joint-space path from the start with the index of the
/// accepted trajectory it duplicates (-1 when none does).
struct RoundView {
  std::span<const Trajectory> accepted;
  std::span<const Trajectory> direct;
  std::span<const int> direct_taken;
};

Attempt run_attempt(const CollisionWorld& world, const Eigen::VectorXd& start, const std::vector<Eigen::VectorXd>& goals,
                    const RoundView& view, const SamplerOptions& options, const AttemptSpec& spec,
                    Clock::time_point run_deadline) {
  const std::span<const Trajectory> accepted = view.accepted;
  Rng rng(spec.seed);
  const DiversityOptions& div = options.diversity;
  nlohmann::json record = nlohmann::json::object();

  // (b) and (c): virtual spheres.
  std::vector<VirtualSphere> spheres;
  // Spheres must leave the start and every goal configuration valid: keep them 5 cm clear of
  // the landmark points (held object, tool, wrist, elbow) at those configurations.
  std::vector<Eigen::Vector3d> endpoint_points;
  {
    const RobotModel& robot = world.robot();
    std::vector<Pose> frames;
    std::vector<const Eigen::VectorXd*> endpoints = {&start};
    for (const auto& g : goals) endpoints.push_back(&g);
    for (const Eigen::VectorXd* q : endpoints) {
      robot.forward_kinematics(*q, frames);
      endpoint_points.push_back(world.held_pose(frames.back()).translation());
      endpoint_points.push_back(frames.back().translation());
      endpoint_points.push_back(frames[robot.wrist_frame()].translation());
      endpoint_points.push_back(frames[robot.elbow_frame()].translation());
    }
  }
  const Eigen::Vector3d start_object = endpoint_points[0];
  const Eigen::Vector3d goal_object = world.scene().manipulated.goal.translation();
  auto clear_of_endpoints = [&](const Eigen::Vector3d& c, double r) {
    for (const auto& p : endpoint_points)
      if ((c - p).norm() < r + 0.05) return false;
    return true;
  };
  // Method (c)'s sphere: on the held object's position at a random waypoint of the middle 60%
  // of `waypoints`, radius drawn, kept clear of the endpoints. Its waypoint and radius, or
  // nothing when it would come too close to them.
  auto block_waypoint = [&](const std::vector<Waypoint>& waypoints) -> std::optional<std::pair<std::size_t, double>> {
    const std::size_t lo = waypoints.size() / 5, hi = std::max(lo + 1, 4 * waypoints.size() / 5);
    const std::size_t index = lo + static_cast<std::size_t>(rng() % (hi - lo));
    const Eigen::Vector3d c = waypoints[index].object.translation();
    const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
    if (!clear_of_endpoints(c, r)) return std::nullopt;
    spheres.push_back({c, r});
    return std::pair{index, r};
  };
  if (spec.diversity && div.random_obstacles && div.random_obstacles_max > 0 && uniform(rng, 0, 1) < 0.8) {
    Eigen::AlignedBox3d region(start_object.cwiseMin(goal_object), start_object.cwiseMax(goal_object));
    region.min() -= Eigen::Vector3d::Constant(0.25);
    region.max() += Eigen::Vector3d::Constant(0.25);
    const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(div.random_obstacles_max));
    nlohmann::json placed = nlohmann::json::array();
    for (int tries = 0; tries < 20 * wanted && static_cast<int>(placed.size()) < wanted; ++tries) {
      const double r = uniform(rng, div.obstacle_radius_min, div.obstacle_radius_max);
      Eigen::Vector3d c;
      for (int k = 0; k < 3; ++k) c[k] = uniform(rng, region.min()[k], region.max()[k]);
      bool free = clear_of_endpoints(c, r);
      for (std::size_t i = 0; free && i < world.scene().objects.size(); ++i)
        free = world.object_bounds(i).exteriorDistance(c) > r;
      if (!free) continue;
      spheres.push_back({c, r});
      placed.push_back({c.x(), c.y(), c.z(), r});
    }
    if (!placed.empty()) record["random_obstacles"] = placed;
  }
  if (spec.diversity && div.block_waypoints && div.blocked_waypoints_max > 0 && !accepted.empty() &&
      uniform(rng, 0, 1) < 0.9) {
    const int wanted = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(div.blocked_waypoints_max));
    nlohmann::json blocked = nlohmann::json::array();
    for (int tries = 0; tries < 10 * wanted && static_cast<int>(blocked.size()) < wanted; ++tries) {
      const std::size_t which = static_cast<std::size_t>(rng() % accepted.size());
      if (const auto placed = block_waypoint(accepted[which].waypoints))
        blocked.push_back({{"trajectory", accepted[which].id}, {"waypoint", placed->first}, {"radius", placed->second}});
    }
    if (!blocked.empty()) record["blocked_waypoints"] = blocked;
  }

  // Goals: a random non-empty subset of the goal configurations adds diversity at the end.
  std::vector<std::size_t> goal_order(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i) goal_order[i] = i;
  std::size_t goal_count = goals.size();
  if (spec.only_goal) {
    goal_order = {*spec.only_goal % goals.size()};
    goal_count = 1;
  } else if (spec.diversity) {
    for (std::size_t i = goal_order.size(); i > 1; --i) std::swap(goal_order[i - 1], goal_order[rng() % i]);
    goal_count = 1 + static_cast<std::size_t>(rng() % goals.size());
  }

  // The straight path to a goal is where smoothing ends whenever the attempt's spheres leave it
  // open: once a trajectory near it is accepted, block it (a sphere on its object position at
  // a waypoint in its middle 60%), or the attempt ends as that trajectory's near-duplicate.
  if (spec.diversity && div.block_waypoints && !view.direct.empty()) {
    nlohmann::json blocked = record.value("blocked_waypoints", nlohmann::json::array());
    for (std::size_t i = 0; i < goal_count; ++i) {
      const std::size_t g = goal_order[i];
      if (view.direct_taken[g] < 0) continue;
      const auto& waypoints = view.direct[g].waypoints;
      auto open = [&] {
        for (const Waypoint& w : waypoints) {
          const Eigen::Vector3d points[] = {w.object.translation(), w.tool.translation(), w.wrist, w.elbow};
          if (inside_any(spheres, points)) return false;
        }
        return true;
      };
      for (int tries = 0; tries < 10 && open(); ++tries)
        if (const auto placed = block_waypoint(waypoints))
          blocked.push_back({{"trajectory", accepted[static_cast<std::size_t>(view.direct_taken[g])].id},
                             {"straight_to_goal", g},
                             {"waypoint", placed->first},
                             {"radius", placed->second}});
    }
    if (!blocked.empty()) record["blocked_waypoints"] = blocked;
  }

  // (d) level candidates: the band is the tolerance less a 10% margin for what the planner's
  // 0.08 rad checks miss between states (the output is checked against the full tolerance).
  std::optional<LevelBand> band;
  if (spec.level) {
    const Eigen::Vector3d up = world.scene().manipulated.goal.linear().col(2);
    const double start_tilt = held_tilt(world, world.robot().tool_pose(start), up);
    if (start_tilt > div.level_tolerance) {
      record["level"] = {{"skipped", "the start is tilted beyond the tolerance"},
                         {"start_tilt", start_tilt},
                         {"tolerance", div.level_tolerance}};
    } else {
      band = LevelBand{up, std::max(start_tilt, 0.9 * div.level_tolerance)};
      record["level"] = {{"tolerance", div.level_tolerance}};
    }
  }

  // A level attempt draws most of its samples near the straight paths to its goals before
  // pulling them into the band (on the default scene this halves its validity checks,
  // docs/benchmarks.md).
  std::shared_ptr<Focus> focus;
  if (band && div.level_focus_fraction > 0.0) {
    focus = std::make_shared<Focus>();
    focus->start = start;
    for (std::size_t i = 0; i < goal_count; ++i) focus->goals.push_back(goals[goal_order[i]]);
    focus->fraction = div.level_focus_fraction;
    focus->sigma = div.level_focus_sigma;
  }
  PlanningContext context = make_context(world, start, spheres, seed32(rng), options.planning_resolution, band, focus);
  auto pdef = std::make_shared<ob::ProblemDefinition>(context.si);
  {
    ob::ScopedState<> state(context.space);
    to_state(start, state.get());
    pdef->addStartState(state);
  }
  auto goal = std::make_shared<ob::GoalStates>(context.si);
  for (std::size_t i = 0; i < goal_count; ++i) {
    ob::ScopedState<> state(context.space);
    to_state(goals[goal_order[i]], state.get());
    goal->addState(state);
  }
  pdef->setGoal(goal);

  ob::PlannerPtr planner;
  const std::uint32_t planner_seed = seed32(rng);
  if (spec.planner == "rrt") {
    auto rrt = std::make_shared<SeededRRT>(context.si, planner_seed);
    rrt->setProblemDefinition(pdef);
    rrt->setup();
    if (spec.diversity && div.random_goal_bias) {
      const double bias = uniform(rng, div.goal_bias_min, div.goal_bias_max);
      rrt->setGoalBias(bias);
      record["goal_bias"] = bias;
    }
    planner = rrt;
  } else {
    auto connect = std::make_shared<SeededRRTConnect>(context.si, planner_seed);
    connect->setProblemDefinition(pdef);
    connect->setup();
    if (spec.diversity && div.random_goal_bias) {
      const double scale = uniform(rng, div.range_min, div.range_max);
      connect->setRange(connect->getRange() * scale);
      record["range_scale"] = scale;
    }
    planner = connect;
  }
  record["goals"] = goal_count;

  Attempt attempt;
  const auto deadline = std::min(run_deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                                  std::chrono::duration<double>(options.time_per_trajectory)));
  const std::size_t budget = options.max_checks_per_attempt;
  ArmValidityChecker& checker = *context.checker;
  bool timed_out = false;
  // Restarts: the cost of a planner call is heavy-tailed (on the PR2 scene a few level
  // attempts took 5,000 to 20,000 checks against a median of 500), and a fresh tree usually
  // solves the same problem much sooner than the stuck one. The trees are discarded after
  // `restart_checks` checks without a solution, then after twice as many, and so on, within
  // the attempt's budget; the planner's generator and the samplers' seeds continue, so the
  // outcome stays a function of the attempt's seed.
  std::size_t allowance = options.restart_checks > 0 ? options.restart_checks : budget;
  std::size_t limit = std::min(budget, allowance);
  const ob::PlannerTerminationCondition ptc([&] {
    if (checker.checks > limit) return true;
    if (Clock::now() > deadline) {
      timed_out = true;
      return true;
    }
    return false;
  });
  ob::PlannerStatus status = planner->solve(ptc);
  while (status != ob::PlannerStatus::EXACT_SOLUTION && !timed_out && limit < budget) {
    planner->clear();
    pdef->clearSolutionPaths();
    allowance *= 2;
    limit = std::min(budget, checker.checks + allowance);
    status = planner->solve(ptc);
  }
  attempt.timed_out = timed_out;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return attempt;

  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(context.si, seed32(rng));
  if (spec.full_simplify) {
    for (int pass = 0; pass < 4; ++pass) {
      simplifier.reduceVertices(path);
      simplifier.shortcutPath(path);
    }
    simplifier.collapseCloseVertices(path);
  } else {
    // Two passes; the virtual spheres stay in the checker, so smoothing keeps the detour
    // that made this candidate different.
    for (int pass = 0; pass < 2; ++pass) {
      const auto steps = static_cast<unsigned int>(
          std::ceil(options.shortcut_fraction * static_cast<double>(std::max<std::size_t>(path.getStateCount(), 10))));
      simplifier.reduceVertices(path, steps);
      simplifier.shortcutPath(path, steps);
    }
  }

  attempt.trajectory = make_trajectory(world, to_configurations(path, world.robot().dof()), options.waypoints, options.timing);
  attempt.trajectory.method = spec.planner;
  attempt.trajectory.diversity = record;
  // A near-duplicate of a trajectory accepted in an earlier round needs no validation.
  for (const Trajectory& other : accepted)
    if (object_path_distance(attempt.trajectory, other) < div.min_separation) {
      attempt.outcome = Attempt::Outcome::kDuplicate;
      return attempt;
    }
  if (band) {
    const double bound = level_tilt_bound(world, attempt.trajectory, band->up, div.level_tolerance);
    attempt.trajectory.diversity["level"]["max_tilt"] = bound;
    if (bound > div.level_tolerance) {
      attempt.outcome = Attempt::Outcome::kInvalid;
      return attempt;
    }
  }
  attempt.outcome = trajectory_is_valid(world, attempt.trajectory, options.segment_resolution) ? Attempt::Outcome::kPlanned
                                                                                              : Attempt::Outcome::kInvalid;
  return attempt;
}

void check_options(const SamplerOptions& options) {
  if (options.planner != "rrtconnect" && options.planner != "rrt")
    throw InputError("", "--planner", "expected rrtconnect or rrt, got '" + options.planner + "'");
  if (options.waypoints < 2 || options.waypoints > 10000) throw InputError("", "--waypoints", "must be in 2..10000");
  if (options.count == 0 || options.count > 10000) throw InputError("", "--count", "must be in 1..10000");
  if (!(options.segment_resolution.joint > 0.0) || !(options.segment_resolution.cartesian > 0.0))
    throw InputError("", "segment_resolution", "must be positive");
  if (!(options.planning_resolution > 0.0)) throw InputError("", "planning_resolution", "must be positive");
  if (!(options.diversity.level_focus_fraction >= 0.0 && options.diversity.level_focus_fraction <= 1.0))
    throw InputError("", "--level-focus-fraction", "must be in [0, 1]");
  if (!(options.diversity.level_focus_sigma > 0.0 && options.diversity.level_focus_sigma <= 10.0))
    throw InputError("", "--level-focus-sigma", "must be in (0, 10]");
  if (!(options.shortcut_fraction > 0.0) || options.shortcut_fraction > 100.0)
    throw InputError("", "shortcut_fraction", "must be in (0, 100]");
  if (!(options.time_per_trajectory > 0.0) || options.time_per_trajectory > 1e6)
    throw InputError("", "--time-per-trajectory", "must be a positive number of seconds, at most 1e6");
  if (!(options.time_budget > 0.0) || options.time_budget > 1e6)
    throw InputError("", "--time-budget", "must be a positive number of seconds, at most 1e6");
  if (!(options.diversity.min_separation >= 0.0) || !std::isfinite(options.diversity.min_separation))
    throw InputError("", "--min-separation", "must be a finite distance >= 0");
  if (!(options.diversity.level_fraction >= 0.0) || options.diversity.level_fraction > 1.0)
    throw InputError("", "level_fraction", "must be in [0, 1]");
  if (!(options.diversity.level_tolerance > 0.0) || !(options.diversity.level_tolerance < std::numbers::pi / 2))
    throw InputError("", "level_tolerance", "must be an angle in (0, pi/2) rad");
  if (options.threads > 1024) throw InputError("", "--threads", "at most 1024 threads");
}

/// Start and goal checks shared by both entry points; returns false with the report filled in.
bool prepare(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
             std::vector<Eigen::VectorXd>& goals, SampleReport& report) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  CollisionWorkspace workspace = world.make_workspace();
  if (!world.is_valid(start, workspace)) {
    report.status = SampleStatus::kStartInvalid;
    report.message = "the start configuration is in collision or outside the joint limits";
    return false;
  }
  IkSolver solver(world.robot());
  IkOptions ik;
  ik.seed = derive_seed(options.seed, 0x60a1);
  ik.initial_guess = start;
  ik.max_attempts = static_cast<int>(std::max<std::size_t>(60, 12 * options.goal_configurations));
  goals = solver.solve_many(world.goal_tool_pose(), std::max<std::size_t>(1, options.goal_configurations), 0.2, ik,
                            [&](const Eigen::VectorXd& q) { return world.is_valid(q, workspace); });
  // Continuous joints of each goal: the value nearest the start's (see make_context).
  for (Eigen::VectorXd& goal : goals)
    for (std::size_t j = 0; j < world.robot().dof(); ++j)
      if (world.robot().joints()[j].continuous()) {
        const auto i = static_cast<Eigen::Index>(j);
        double delta = std::remainder(goal[i] - start[i], 2 * std::numbers::pi);
        if (delta >= std::numbers::pi) delta -= 2 * std::numbers::pi;
        goal[i] = start[i] + delta;
      }
  // Distinct by at least 0.2 rad once unwrapped (solve_many compared wrapped angles).
  std::vector<Eigen::VectorXd> distinct;
  for (const Eigen::VectorXd& goal : goals) {
    bool far = true;
    for (const Eigen::VectorXd& other : distinct) far = far && (goal - other).cwiseAbs().maxCoeff() >= 0.2;
    if (far) distinct.push_back(goal);
  }
  goals = std::move(distinct);
  report.goal_configurations = goals.size();
  if (goals.empty()) {
    report.status = SampleStatus::kGoalUnreachable;
    report.message = "no collision-free configuration reaches the goal pose (" + std::to_string(ik.max_attempts) +
                     " IK attempts)";
    return false;
  }
  return true;
}

/// The start of every entry point: options checked, start and goals prepared, deadline set.
struct RunSetup {
  Clock::time_point started;
  Clock::time_point deadline;
  std::vector<Eigen::VectorXd> goals;
};

std::optional<RunSetup> begin_run(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
                                  SampleReport& report) {
  check_options(options);
  RunSetup setup;
  setup.started = Clock::now();
  if (!prepare(world, start, options, setup.goals, report)) return std::nullopt;
  setup.deadline =
      setup.started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_budget));
  return setup;
}

double seconds_since(Clock::time_point started) { return std::chrono::duration<double>(Clock::now() - started).count(); }

/// Counts a finished attempt in the report; true when it produced a usable trajectory.
bool tally(SampleReport& report, const Attempt& attempt) {
  report.time_budget_hit = report.time_budget_hit || attempt.timed_out;
  switch (attempt.outcome) {
    case Attempt::Outcome::kNoPath: ++report.planner_failures; return false;
    case Attempt::Outcome::kInvalid: ++report.invalid; return false;
    case Attempt::Outcome::kDuplicate: ++report.duplicates; return false;
    case Attempt::Outcome::kPlanned: return true;
  }
  return false;
}

/// Method (d) takes the attempts where floor(i x fraction) steps up: exactly that fraction of
/// any run of attempts, spread evenly, whatever the round size and thread count.
bool is_level_attempt(std::size_t index, double fraction) {
  const auto i = static_cast<double>(index);
  return std::floor((i + 1.0) * fraction) > std::floor(i * fraction);
}

std::size_t thread_count(const SamplerOptions& options) {
  return options.threads > 0 ? options.threads : static_cast<std::size_t>(tbb::info::default_concurrency());
}

}  // namespace

const char* sample_status_name(SampleStatus status) {
  switch (status) {
    case SampleStatus::kComplete: return "complete";
    case SampleStatus::kPartial: return "partial";
    case SampleStatus::kStartInvalid: return "start-invalid";
    case SampleStatus::kGoalUnreachable: return "goal-unreachable";
    case SampleStatus::kNoPath: return "no-path";
  }
  return "?";
}

bool trajectory_is_valid(const CollisionWorld& world, const Trajectory& trajectory, const SegmentResolution& resolution,
                         std::string* why) {
  CollisionWorkspace workspace = world.make_workspace();
  const auto& w = trajectory.waypoints;
  auto waypoint_invalid = [&](std::size_t i) {
    if (world.is_valid(w[i].q, workspace)) return false;
    if (why) *why = "waypoint " + std::to_string(i) + " is in collision or outside the limits";
    return true;
  };
  // The farthest a point of the held object lies from its frame origin (sampled check).
  const Eigen::AlignedBox3d held = world_bounds(world.scene().manipulated.shape, Pose::Identity());
  const double held_radius = held.isEmpty() ? 0.0 : held.min().cwiseAbs().cwiseMax(held.max().cwiseAbs()).norm();
  constexpr double kHandMargin = 0.1;  // fingers and palm beyond the tool frame
  // Segment i-1 to i at the spacing of `resolution`, its ends already valid.
  auto sampled_segment_free = [&](std::size_t i) {
    const Eigen::VectorXd step = w[i].q - w[i - 1].q;
    // Motion between the segment's ends of the held object (its farthest point: translation
    // plus rotation times its radius), the hand (tool frame plus 10 cm) and the wrist and elbow.
    const Waypoint& a = w[i - 1];
    const Waypoint& b = w[i];
    const double object_turn = rotation_distance(a.object.linear(), b.object.linear());
    const double tool_turn = rotation_distance(a.tool.linear(), b.tool.linear());
    const double motion = std::max({(b.object.translation() - a.object.translation()).norm() + object_turn * held_radius,
                                    (b.tool.translation() - a.tool.translation()).norm() + tool_turn * kHandMargin,
                                    (b.wrist - a.wrist).norm(), (b.elbow - a.elbow).norm()});
    const int pieces = static_cast<int>(std::max(std::ceil(step.cwiseAbs().maxCoeff() / resolution.joint),
                                                 std::ceil(motion / resolution.cartesian)));
    for (int k = 1; k < pieces; ++k)
      if (!world.is_valid(w[i - 1].q + (static_cast<double>(k) / pieces) * step, workspace)) return false;
    return true;
  };
  // The certified check tests a segment's ends itself; the sampled one before its interior.
  if (!w.empty() && (w.size() == 1 || !resolution.certified) && waypoint_invalid(0)) return false;
  for (std::size_t i = 1; i < w.size(); ++i) {
    bool free = false;
    if (resolution.certified) {
      free = world.segment_is_valid(w[i - 1].q, w[i].q, resolution.joint, resolution.cartesian, workspace);
      if (!free && (waypoint_invalid(i - 1) || waypoint_invalid(i))) return false;
    } else {
      if (waypoint_invalid(i)) return false;
      free = sampled_segment_free(i);
    }
    if (!free) {
      if (why) *why = "segment " + std::to_string(i - 1) + "-" + std::to_string(i) + " is in collision";
      return false;
    }
  }
  return true;
}

SampleReport sample_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options,
                                 const SampleProgress& progress) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  const auto& goals = setup->goals;
  const auto run_deadline = setup->deadline;
  const std::size_t max_attempts = options.max_attempts > 0 ? options.max_attempts : 8 * options.count;
  const std::size_t round_size = std::max<std::size_t>(1, options.round_size);
  const std::size_t threads = thread_count(options);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(static_cast<int>(threads));
  std::vector<Trajectory> accepted;
  accepted.reserve(options.count);
  std::vector<Trajectory> direct;  // per goal configuration: the straight path from the start (method (c))
  if (options.diversity.block_waypoints)
    for (const Eigen::VectorXd& goal : goals)
      direct.push_back(make_trajectory(world, {start, goal}, options.waypoints, options.timing));
  if (progress) progress(0, options.count);
  while (accepted.size() < options.count && report.attempts < max_attempts) {
    if (Clock::now() > run_deadline) {
      report.time_budget_hit = true;
      break;
    }
    const std::size_t first = report.attempts;
    const std::size_t n = std::min(round_size, max_attempts - first);
    // Every attempt of the round sees the trajectories accepted before the round. The round
    // runs in waves of at most as many attempts as are still wanted, so that the attempts
    // after the count is reached are not run; a wave's results are the same as in a whole
    // round (the waves depend on the count alone, not on the thread count).
    const std::size_t visible = accepted.size();
    std::vector<int> round_taken(direct.size(), -1);
    for (std::size_t g = 0; g < direct.size(); ++g)
      for (std::size_t i = 0; i < visible && round_taken[g] < 0; ++i)
        if (object_path_distance(direct[g], accepted[i]) < options.diversity.min_separation)
          round_taken[g] = static_cast<int>(i);
    std::size_t next = 0;
    while (next < n && accepted.size() < options.count) {
      const std::size_t wave = std::min(n - next, options.count - accepted.size());
      std::vector<Attempt> results(wave);
      const RoundView view{std::span<const Trajectory>(accepted.data(), visible), direct, round_taken};
      arena.execute([&] {
        tbb::parallel_for(std::size_t{0}, wave, [&](std::size_t k) {
          const std::size_t index = first + next + k;
          AttemptSpec spec;
          spec.seed = derive_seed(options.seed, index);
          spec.planner = options.planner;
          spec.level = options.diversity.level && is_level_attempt(index, options.diversity.level_fraction);
          results[k] = run_attempt(world, start, goals, view, options, spec, run_deadline);
        });
      });
      next += wave;
      report.attempts += wave;
      for (std::size_t k = 0; k < wave; ++k) {
        Attempt& attempt = results[k];
        if (!tally(report, attempt)) continue;
        // The attempt has been compared with the trajectories its round saw; the rest are the
        // round's own.
        bool distinct = true;
        for (std::size_t i = visible; i < accepted.size() && distinct; ++i)
          distinct = object_path_distance(attempt.trajectory, accepted[i]) >= options.diversity.min_separation;
        if (!distinct) {
          ++report.duplicates;
          continue;
        }
        std::ostringstream id;
        id << "c" << (accepted.size() < 10 ? "0" : "") << accepted.size();
        attempt.trajectory.id = id.str();
        accepted.push_back(std::move(attempt.trajectory));
        if (progress) progress(accepted.size(), options.count);
      }
    }
  }
  report.trajectories = std::move(accepted);
  report.seconds = seconds_since(setup->started);
  if (report.trajectories.size() == options.count) {
    report.status = SampleStatus::kComplete;
  } else {
    report.status = report.trajectories.empty() ? SampleStatus::kNoPath : SampleStatus::kPartial;
    std::ostringstream message;
    message << "found " << report.trajectories.size() << " of " << options.count << " distinct trajectories in "
            << report.attempts << " attempts (" << report.planner_failures << " without a path, " << report.duplicates
            << " near-duplicates, " << report.invalid << " invalid after smoothing"
            << (report.time_budget_hit ? ", a time cap was reached" : "") << ")";
    report.message = message.str();
  }
  return report;
}

SampleReport plain_rrtconnect_trajectories(const CollisionWorld& world, const Eigen::VectorXd& start,
                                          const SamplerOptions& options, std::size_t solves) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  for (std::size_t k = 0; k < solves; ++k) {
    AttemptSpec spec;
    spec.seed = derive_seed(options.seed ^ 0x91a1dULL, k);
    spec.planner = "rrtconnect";
    spec.diversity = false;
    Attempt attempt = run_attempt(world, start, setup->goals, {}, options, spec, setup->deadline);
    ++report.attempts;
    if (!tally(report, attempt)) continue;
    attempt.trajectory.id = "p" + std::to_string(k);
    report.trajectories.push_back(std::move(attempt.trajectory));
  }
  report.seconds = seconds_since(setup->started);
  report.status = report.trajectories.size() == solves ? SampleStatus::kComplete
                  : report.trajectories.empty()        ? SampleStatus::kNoPath
                                                       : SampleStatus::kPartial;
  return report;
}

SampleReport geometric_trajectory(const CollisionWorld& world, const Eigen::VectorXd& start, const SamplerOptions& options) {
  SampleReport report;
  const auto setup = begin_run(world, start, options, report);
  if (!setup) return report;
  constexpr std::size_t kSolves = 8;
  std::vector<Attempt> results(kSolves);
  const std::size_t threads = thread_count(options);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, kSolves, [&](std::size_t k) {
      AttemptSpec spec;
      spec.seed = derive_seed(options.seed ^ 0x9e0e7a1cULL, k);
      spec.planner = "rrtconnect";
      spec.diversity = false;
      spec.full_simplify = true;
      spec.only_goal = k;  // the solves cycle through the goal configurations
      results[k] = run_attempt(world, start, setup->goals, {}, options, spec, setup->deadline);
    });
  });
  report.attempts = kSolves;
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < kSolves; ++k) {
    if (!tally(report, results[k])) continue;
    if (!best || results[k].trajectory.joint_length < results[*best].trajectory.joint_length) best = k;
  }
  report.seconds = seconds_since(setup->started);
  if (!best) {
    report.status = SampleStatus::kNoPath;
    report.message = "no RRTConnect solve found a path in " + std::to_string(kSolves) + " attempts";
    return report;
  }
  Trajectory trajectory = std::move(results[*best].trajectory);
  trajectory.id = "geometric";
  trajectory.method = "geometric";
  trajectory.diversity = {{"solves", kSolves}, {"chosen", *best}};
  report.trajectories.push_back(std::move(trajectory));
  report.status = SampleStatus::kComplete;
  return report;
}

namespace {

/// A valid joint-space path from `from` to `to`: the straight segment when it is free, else a
/// shortcut RRTConnect path; nothing when the planner's budget runs out.
std::optional<std::vector<Eigen::VectorXd>> plan_segment(const CollisionWorld& world, const Eigen::VectorXd& from,
                                                         const Eigen::VectorXd& to, const SamplerOptions& options,
                                                         std::uint64_t seed) {
  Rng rng(seed);
  // The window of continuous joints is centred between the two ends, so both lie inside it.
  // Motions are checked at the output check's joint resolution: a correction is one path,
  // and a path that passes the final check at the first try is worth the finer checks.
  const Eigen::VectorXd centre = 0.5 * (from + to);
  PlanningContext context = make_context(world, centre, {}, seed32(rng),
                                         std::min(options.planning_resolution, options.segment_resolution.joint));
  ob::ScopedState<> a(context.space), b(context.space);
  to_state(from, a.get());
  to_state(to, b.get());
  if (context.si->checkMotion(a.get(), b.get())) return std::vector<Eigen::VectorXd>{from, to};
  auto pdef = std::make_shared<ob::ProblemDefinition>(context.si);
  pdef->setStartAndGoalStates(a.get(), b.get());
  auto planner = std::make_shared<SeededRRTConnect>(context.si, seed32(rng));
  planner->setProblemDefinition(pdef);
  planner->setup();
  ArmValidityChecker& checker = *context.checker;
  const std::size_t budget = options.max_checks_per_attempt;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.time_per_trajectory));
  const ob::PlannerTerminationCondition ptc([&] { return checker.checks > budget || Clock::now() > deadline; });
  if (planner->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;
  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(context.si, seed32(rng));
  for (int pass = 0; pass < 2; ++pass) {
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
  }
  return to_configurations(path, world.robot().dof());
}

}  // namespace

const char* correction_status_name(CorrectionStatus status) {
  switch (status) {
    case CorrectionStatus::kPlanned: return "planned";
    case CorrectionStatus::kWaypointInvalid: return "waypoint-invalid";
    case CorrectionStatus::kNoPath: return "no-path";
  }
  return "?";
}

CorrectionReport replan_through_waypoint(const CollisionWorld& world, const Trajectory& base, std::size_t index,
                                         const Eigen::VectorXd& via, const SamplerOptions& options) {
  check_options(options);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const RobotModel& robot = world.robot();
  const std::size_t count = base.waypoints.size();
  if (count < 3 || index == 0 || index + 1 >= count)
    throw InputError("", "waypoint",
                     "waypoint " + std::to_string(index) + " is not an interior waypoint (1 to " +
                         std::to_string(count < 3 ? 0 : count - 2) + ")");
  if (static_cast<std::size_t>(via.size()) != robot.dof())
    throw InputError("", "q", "expected " + std::to_string(robot.dof()) + " joint values, got " + std::to_string(via.size()));
  if (!via.allFinite()) throw InputError("", "q", "joint values must be finite numbers");
  Eigen::VectorXd target = via;
  for (std::size_t j = 0; j < robot.dof(); ++j)
    if (robot.joints()[j].continuous()) {
      const auto i = static_cast<Eigen::Index>(j);
      target[i] = base.waypoints[index].q[i] + std::remainder(target[i] - base.waypoints[index].q[i], 2 * std::numbers::pi);
    }
  if (!robot.within_limits(target, 1e-9)) throw InputError("", "q", "a joint value is outside its limits");

  CorrectionReport report;
  CollisionWorkspace workspace = world.make_workspace();
  if (!world.is_valid(target, workspace)) {
    report.status = CorrectionStatus::kWaypointInvalid;
    report.message = "the corrected waypoint " + std::to_string(index) + " is in collision";
    return report;
  }
  const Eigen::VectorXd& start = base.waypoints.front().q;
  const Eigen::VectorXd& goal = base.waypoints.back().q;
  constexpr std::size_t kAttempts = 4;
  std::size_t no_path = 0, invalid = 0;
  std::string why;
  for (std::size_t attempt = 0; attempt < kAttempts; ++attempt) {
    ++report.attempts;
    const std::uint64_t seed = derive_seed(options.seed ^ 0xc022ec7ULL, attempt);
    const auto first = plan_segment(world, start, target, options, derive_seed(seed, 0));
    const auto second = first ? plan_segment(world, target, goal, options, derive_seed(seed, 1)) : std::nullopt;
    if (!first || !second) {
      ++no_path;
      continue;
    }
    // Waypoints shared between the two sides in proportion to their joint-space lengths, so
    // the spacing stays even and `via` is one of them.
    const double l1 = joint_path_length(*first), l2 = joint_path_length(*second);
    const double share = l1 + l2 > 0.0 ? l1 / (l1 + l2) : 0.5;
    const auto via_index = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::lround(share * static_cast<double>(count - 1))), 1, count - 2);
    std::vector<Eigen::VectorXd> samples = resample_path(*first, via_index + 1);
    const std::vector<Eigen::VectorXd> rest = resample_path(*second, count - via_index);
    samples.insert(samples.end(), rest.begin() + 1, rest.end());
    Trajectory trajectory = trajectory_from_waypoints(world, samples, options.timing);
    if (!trajectory_is_valid(world, trajectory, options.segment_resolution, &why)) {
      ++invalid;
      continue;
    }
    trajectory.id = base.id + "+w" + std::to_string(index);
    trajectory.method = "waypoint-correction";
    trajectory.diversity = {
        {"corrected_from", base.id}, {"waypoint", index}, {"via_index", via_index}, {"attempt", attempt}};
    report.via_index = via_index;
    report.status = CorrectionStatus::kPlanned;
    report.trajectory = std::move(trajectory);
    return report;
  }
  report.status = CorrectionStatus::kNoPath;
  report.message = "no valid path through the corrected waypoint " + std::to_string(index) + " in " +
                   std::to_string(kAttempts) + " attempts (" + std::to_string(no_path) + " without a path, " +
                   std::to_string(invalid) + " invalid once resampled" + (why.empty() ? "" : ": " + why) + ")";
  return report;
}

}  // namespace coactive
