// The simulated user's feedback models (docs/protocol.md, *Feedback models*): the re-rank
// models over a ranking and the simulated waypoint correction. They read the user's scores and
// the scenario; they do not touch a learner.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coactive/core/error.h"
#include "coactive/eval/evaluation.h"

namespace coactive {

FeedbackModel parse_feedback_model(const std::string& name, const std::string& field) {
  if (name == "click-one-to-replace-top") return FeedbackModel::kClickOneToReplaceTop;
  if (name == "click-one-from-5") return FeedbackModel::kClickOneFromFive;
  if (name == "approximate-argmax") return FeedbackModel::kApproximateArgmax;
  if (name == "approximate-argmax-robot") return FeedbackModel::kApproximateArgmaxRobot;
  if (name == "waypoint-correction") return FeedbackModel::kWaypointCorrection;
  if (name == "mixed") return FeedbackModel::kMixed;
  throw InputError("", field,
                   "unknown feedback model '" + name +
                       "' (expected click-one-to-replace-top, click-one-from-5, approximate-argmax, "
                       "approximate-argmax-robot, waypoint-correction or mixed)");
}

const char* feedback_model_name(FeedbackModel model) {
  switch (model) {
    case FeedbackModel::kClickOneToReplaceTop: return "click-one-to-replace-top";
    case FeedbackModel::kClickOneFromFive: return "click-one-from-5";
    case FeedbackModel::kApproximateArgmax: return "approximate-argmax";
    case FeedbackModel::kApproximateArgmaxRobot: return "approximate-argmax-robot";
    case FeedbackModel::kWaypointCorrection: return "waypoint-correction";
    case FeedbackModel::kMixed: return "mixed";
  }
  return "?";
}

std::optional<std::size_t> user_feedback(FeedbackModel model, const std::vector<std::size_t>& order,
                                         const std::vector<double>& user_scores, Rng& rng, double margin) {
  if (order.empty()) return std::nullopt;
  const std::size_t top = order.front();
  const double top_score = user_scores[top];
  const double wanted = top_score + margin;  // what a candidate must beat to be preferred
  switch (model) {
    case FeedbackModel::kClickOneToReplaceTop:
      for (std::size_t r = 1; r < order.size(); ++r)
        if (user_scores[order[r]] > wanted) return order[r];
      return std::nullopt;
    case FeedbackModel::kClickOneFromFive: {
      std::size_t best = top;
      for (std::size_t r = 1; r < std::min<std::size_t>(5, order.size()); ++r)
        if (user_scores[order[r]] > user_scores[best]) best = order[r];
      if (best == top || !(user_scores[best] > wanted)) return std::nullopt;
      return best;
    }
    case FeedbackModel::kApproximateArgmax: {
      // Five distinct candidates uniformly at random (partial Fisher-Yates on the ranking).
      std::vector<std::size_t> pool = order;
      const std::size_t draws = std::min<std::size_t>(5, pool.size());
      for (std::size_t i = 0; i < draws; ++i) std::swap(pool[i], pool[i + static_cast<std::size_t>(rng() % (pool.size() - i))]);
      std::size_t best = pool[0];
      for (std::size_t i = 1; i < draws; ++i)
        if (user_scores[pool[i]] > user_scores[best]) best = pool[i];
      if (!(user_scores[best] > wanted)) return std::nullopt;
      return best;
    }
    case FeedbackModel::kWaypointCorrection:
    case FeedbackModel::kMixed:
    case FeedbackModel::kApproximateArgmaxRobot:
      throw std::invalid_argument("user_feedback: not a re-rank feedback model with the robot's top as y_t");
  }
  return std::nullopt;
}

WaypointCorrection simulate_waypoint_correction(const Scenario& scenario, const std::vector<std::size_t>& order,
                                                const std::vector<double>& user_scores,
                                                const std::function<double(const Trajectory&)>& score_new,
                                                const SamplerOptions& planner, std::size_t tries,
                                                double margin) {
  WaypointCorrection out;
  if (order.empty()) return out;
  const std::size_t top = order.front();
  std::size_t best = top;
  for (const std::size_t candidate : order)
    if (user_scores[candidate] > user_scores[best]) best = candidate;
  if (best == top || !(user_scores[best] > user_scores[top] + margin)) return out;
  const Trajectory& a = scenario.trajectories[top];
  const Trajectory& b = scenario.trajectories[best];
  const std::size_t na = a.waypoints.size(), nb = b.waypoints.size();
  if (na < 3 || nb < 2) return out;
  // b's waypoint at the same fraction of the path.
  auto partner = [&](std::size_t i) {
    return static_cast<std::size_t>(std::lround(static_cast<double>(i) * static_cast<double>(nb - 1) / static_cast<double>(na - 1)));
  };
  std::vector<std::pair<double, std::size_t>> offence;
  for (std::size_t i = 1; i + 1 < na; ++i)
    offence.emplace_back((a.waypoints[i].object.translation() - b.waypoints[partner(i)].object.translation()).norm(), i);
  std::stable_sort(offence.begin(), offence.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  if (offence.front().first <= 1e-9) return out;  // the same path: nothing to move
  // Up to `tries` waypoints, most offending first. The labels cannot score a correction: they
  // give the first one the robot can plan, as a user whose moved waypoint cannot be planned
  // moves the next one instead.
  const std::size_t attempts = std::max<std::size_t>(1, std::min(tries, offence.size()));
  std::size_t calls = 0;  // of score_new
  for (std::size_t k = 0; k < attempts; ++k) {
    const std::size_t index = offence[k].second;
    SamplerOptions options = planner;
    options.seed = derive_seed(planner.seed, index);
    CorrectionReport report = replan_through_waypoint(*scenario.world, a, index, b.waypoints[partner(index)].q, options);
    if (report.status != CorrectionStatus::kPlanned) continue;
    if (!score_new) {
      out.trajectory = std::move(report.trajectory);
      return out;
    }
    const double s = score_new(report.trajectory);
    if (!out.score || s > *out.score) {
      out.scored = calls;
      out.score = s;
      out.trajectory = std::move(report.trajectory);
    }
    ++calls;
  }
  if (!out.trajectory) {
    out.replan_failed = true;
    return out;
  }
  if (out.score && !(*out.score > user_scores[top] + margin)) {  // the user would not give a worse trajectory
    out.trajectory.reset();
    out.score.reset();
    out.scored.reset();
  }
  return out;
}

}  // namespace coactive
