#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/core/json_input.h"
#include "coactive/core/random.h"
#include "coactive/core/scene.h"
#include "coactive/planning/trajectory.h"

namespace coactive {

/// The preferences the simulated expert judges a trajectory by (paper, section 6.1), one
/// measure each, computed from the trajectory's geometry (docs/expert.md).
enum class Preference : std::size_t {
  kUpright,                ///< liquids and flowers: largest tilt from upright (rad)
  kFragileLift,            ///< fragile: lift above the higher of the start and goal support gaps (m)
  kFragileSpeed,           ///< fragile: peak speed (m/s)
  kFragileAcceleration,    ///< fragile: peak acceleration (m/s^2)
  kHeavyOverFragile,       ///< heavy: fraction of waypoints with a fragile object below
  kLiquidOverElectronics,  ///< liquid: fraction of waypoints with an electronic object below
  kLiquidNearElectronics,  ///< liquid: closest approach to electronics in transit (m)
  kSpillOverElectronics,   ///< liquid: largest tilt from upright while over electronics (rad)
  kSharpNearHuman,         ///< sharp: closest approach to a person (m)
  kSharpPointing,          ///< sharp: largest |cos| between the blade axis and the direction to a person nearby
  kHotNearHuman,           ///< hot: closest approach to a person (m)
  kOverHuman,              ///< anything: fraction of waypoints with a person below
  kJerk,                   ///< peak jerk of the held object (m/s^3)
  kJointLimits,            ///< smallest margin to a joint limit in transit (fraction of the joint's range)
  kElbowRaise,             ///< largest rise of the elbow relative to the shoulder beyond the start's (m)
  kWristBend,              ///< largest bend between forearm and hand beyond the start's (rad)
  kGrazing,                ///< closest approach to a support surface (top or edge) in transit (m)
  kDetour,                 ///< object path length over the reference length, minus 1
  kUpsAndDowns,            ///< reversals of the vertical direction beyond the first
};

inline constexpr std::size_t kPreferenceCount = 19;

/// Static description of a preference's measure.
struct PreferenceInfo {
  const char* name;  ///< as in profile JSON, e.g. "upright"
  const char* unit;
  /// true: a larger measure is worse (tilts, fractions, jerk); false: a smaller one is
  /// (distances, margins).
  bool larger_is_worse;
};

const PreferenceInfo& preference_info(Preference preference);
/// Every preference in enum order.
const std::array<Preference, kPreferenceCount>& all_preferences();

/// How strongly a user minds one preference. The penalty ramps linearly from 0 at `tolerance`
/// to `weight` at `severe` (in the measure's unit, before strictness); at or beyond `severe`
/// the utility is also capped at `cap`.
struct PreferenceThreshold {
  double tolerance = 0.0;
  double severe = 1.0;
  double weight = 0.5;  ///< in [0, 1]
  double cap = 5.0;     ///< in [1, 5]; 5 is no cap
};

/// A simulated user: thresholds of every preference, strictness and the label noise
/// (docs/expert.md has every built-in user's values).
struct ExpertProfile {
  std::string name = "expert";
  std::string description;
  /// Scales every threshold: tolerances and severe levels of larger-is-worse measures are
  /// divided by it, those of smaller-is-worse measures multiplied. > 1 is stricter.
  double strictness = 1.0;
  /// Indexed by Preference; defaults are the reference expert's (default_thresholds()).
  std::array<PreferenceThreshold, kPreferenceCount> thresholds;
  double noise_sigma = 0.25;        ///< standard deviation of the Gaussian noise on the utility (Likert units)
  double slip_probability = 0.02;   ///< chance of an off-by-one slip after rounding
  double perception_step = 0.1;     ///< s, time step at which speed, acceleration and jerk are seen
  double endpoint_radius = 0.10;    ///< m, waypoints this close to the start or goal position are not "in transit"
  double pointing_range = 0.5;      ///< m, a sharp object closer than this to a person is checked for pointing
  double reversal_hysteresis = 0.02;  ///< m, a vertical reversal counts after this much travel back

  ExpertProfile();

  PreferenceThreshold& threshold(Preference p) { return thresholds[static_cast<std::size_t>(p)]; }
  const PreferenceThreshold& threshold(Preference p) const { return thresholds[static_cast<std::size_t>(p)]; }

  /// Every field; from_json(to_json()) reproduces the profile.
  nlohmann::json to_json() const;
  /// Reads a profile; absent fields keep the reference expert's values.
  /// @throws InputError naming the field: unknown keys, strictness <= 0, negative noise,
  ///         probabilities outside [0, 1], weights outside [0, 1], caps outside [1, 5],
  ///         a severe level not beyond the tolerance in the measure's bad direction
  static ExpertProfile from_json(const JsonField& field);
};

/// The reference expert's thresholds, indexed by Preference.
std::array<PreferenceThreshold, kPreferenceCount> default_thresholds();

/// "expert", "h1", "h2", "g1" .. "g5": the reference labeller and the paper's seven study users
/// (two household, five grocery), each with its own strictness, emphasis and noise.
std::vector<std::string> builtin_user_names();
/// @throws InputError naming `field` for an unknown name
ExpertProfile builtin_user(const std::string& name, const std::string& field = "--user");

/// The per-preference measures of one trajectory. `measure` holds every measure (in its
/// unit), `applies` whether the task makes it relevant; a measure that does not apply is
/// left at its no-violation value (0, or infinity for distances).
struct TrajectoryAssessment {
  std::array<double, kPreferenceCount> measure{};
  std::array<bool, kPreferenceCount> applies{};
  double object_length = 0.0;     ///< m, held object's path length
  double straight_line = 0.0;     ///< m, start to goal position of the held object
  double reference_length = 0.0;  ///< m, the length kDetour compares with
  double peak_speed = 0.0;        ///< m/s
  double peak_acceleration = 0.0; ///< m/s^2
  double peak_jerk = 0.0;         ///< m/s^3
  std::size_t vertical_reversals = 0;

  double value(Preference p) const { return measure[static_cast<std::size_t>(p)]; }
  bool relevant(Preference p) const { return applies[static_cast<std::size_t>(p)]; }
};

/// The share of the utility scale each preference takes away, and which caps bind.
struct UtilityBreakdown {
  std::array<double, kPreferenceCount> penalty{};  ///< in [0, weight]
  double cap = 5.0;                                ///< the lowest binding cap (5: none)
  double utility = 5.0;                            ///< in [1, 5]
};

/// A user who judges trajectories from their geometry the way the paper's expert did, with a
/// profile's thresholds, and gives Likert labels with the profile's noise (docs/expert.md). The
/// judgement is not a function of the learner's features phi.
class SimulatedExpert {
 public:
  explicit SimulatedExpert(ExpertProfile profile = ExpertProfile());

  const ExpertProfile& profile() const { return profile_; }

  /// Every measure of one trajectory; kDetour is measured against the straight line from the
  /// held object's first to its last position.
  /// @pre the trajectory has at least 2 waypoints with nondecreasing time stamps
  TrajectoryAssessment assess(const Scene& scene, const CollisionWorld& world, const Trajectory& trajectory) const;
  /// Assessments of a candidate set: as assess(), but kDetour is measured against the set's
  /// shortest object path (the "natural" path among those offered).
  std::vector<TrajectoryAssessment> assess_candidates(const Scene& scene, const CollisionWorld& world,
                                                      const std::vector<Trajectory>& candidates) const;

  /// Utility in [1, 5] (higher is better) of an assessment, with each penalty.
  UtilityBreakdown explain(const TrajectoryAssessment& assessment) const;
  double utility(const TrajectoryAssessment& assessment) const { return explain(assessment).utility; }

  /// The noiseless utility of one trajectory (kDetour against the straight line).
  double score(const Scene& scene, const CollisionWorld& world, const Trajectory& trajectory) const;
  /// Noiseless utilities of a candidate set (kDetour against the set's shortest path).
  std::vector<double> scores(const Scene& scene, const CollisionWorld& world,
                             const std::vector<Trajectory>& candidates) const;

  /// Likert labels 1..5 of a candidate set: scores() with the noise model, drawing from `rng`
  /// in candidate order (the same seed gives the same labels).
  std::vector<int> label(const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& candidates,
                         Rng& rng) const;
  /// One noisy label of a utility: round(utility + N(0, sigma^2)) clamped to 1..5, then with
  /// probability slip_probability one step up or down (inward at 1 and 5). Draws three numbers.
  int noisy_label(double utility, Rng& rng) const;

 private:
  ExpertProfile profile_;
};

}  // namespace coactive
