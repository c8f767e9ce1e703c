#pragma once
// The sampler's parts that its source files share (not installed): OMPL's state space over the
// arm's joints with its validity checker and seeded samplers (uniform, focused near the straight
// paths to the goals, kept level), seeded planners and simplifier, the planning context of one
// attempt, virtual obstacles and level bands, and one attempt's specification and outcome.
//
// sampler.cpp runs the rounds of attempts (sample_trajectories) and the plain and geometric
// baselines; sampler_attempt.cpp runs one attempt; waypoint_correction.cpp re-plans a
// trajectory through a corrected waypoint.

#include "coactive/planning/sampler.h"
#include "coactive/planning/time_parameterization.h"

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
namespace sampler_detail {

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
inline bool inside_any(std::span<const VirtualSphere> spheres, std::span<const Eigen::Vector3d> points) {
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
inline double held_tilt(const CollisionWorld& world, const Pose& tool, const Eigen::Vector3d& up) {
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
inline double level_tilt_bound(const CollisionWorld& world, const Trajectory& trajectory, const Eigen::Vector3d& up,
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
inline std::shared_ptr<ob::RealVectorStateSampler> make_base_sampler(const ob::StateSpace* space, std::uint32_t seed,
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

inline std::uint32_t seed32(Rng& rng) { return static_cast<std::uint32_t>(rng() >> 32) | 1u; }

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
inline PlanningContext make_context(const CollisionWorld& world, const Eigen::VectorXd& start, std::vector<VirtualSphere> spheres,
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

inline void to_state(const Eigen::VectorXd& q, ob::State* state) {
  auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (Eigen::Index j = 0; j < q.size(); ++j) values[j] = q[j];
}

inline std::vector<Eigen::VectorXd> to_configurations(const og::PathGeometric& path, std::size_t dof) {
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

/// The sampler options' ranges, each error naming its option.
inline void check_options(const SamplerOptions& options) {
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

/// One attempt: a planner call with its diversity settings, smoothed, resampled and checked
/// (sampler_attempt.cpp).
Attempt run_attempt(const CollisionWorld& world, const Eigen::VectorXd& start, const std::vector<Eigen::VectorXd>& goals,
                    const RoundView& view, const SamplerOptions& options, const AttemptSpec& spec,
                    Clock::time_point run_deadline);

}  // namespace sampler_detail
}  // namespace coactive
