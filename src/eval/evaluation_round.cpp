// One round of the coactive loop (paper, Algorithm 1): the learner presents its ranking, the
// user's feedback model answers (re-rank, click one from five, approximate argmax, waypoint
// correction, mixed), the learner updates, and the round's regret and alpha are measured.
#include "evaluation_parts.h"

namespace coactive::eval_detail {

/// One coactive round on a scenario: rank, present the top, take the user's feedback, update.
RoundOutcome coactive_round(Learner& learner, const Prepared& p, Shared& shared, std::uint64_t seed, Rng& rng) {
  const EvalOptions& options = shared.options;
  const auto order = learner.presentation(p.set, seed);
  std::size_t top = order.front();
  // The paper's approximate-argmax: the robot cannot take the argmax over every candidate and
  // presents its best of five drawn at random (partial Fisher-Yates on the ranking, as the
  // user-side reading draws); the user then picks the best of the same five.
  std::vector<std::size_t> drawn;
  if (options.feedback == FeedbackModel::kApproximateArgmaxRobot) {
    drawn = order;
    const std::size_t draws = std::min<std::size_t>(5, drawn.size());
    for (std::size_t i = 0; i < draws; ++i)
      std::swap(drawn[i], drawn[i + static_cast<std::size_t>(rng() % (drawn.size() - i))]);
    drawn.resize(draws);
    std::vector<std::size_t> rank_of(order.size());
    for (std::size_t r = 0; r < order.size(); ++r) rank_of[order[r]] = r;
    top = *std::min_element(drawn.begin(), drawn.end(), [&](std::size_t a, std::size_t b) { return rank_of[a] < rank_of[b]; });
  }
  const double u_top = p.judgement[top];
  RoundOutcome out;
  out.regret = p.best - u_top;
  out.gap = out.regret;
  // What the user perceives this round: the judgement, or with noisy feedback the judgement
  // plus fresh noise per candidate from a generator of its own (the round's stream, which
  // approximate-argmax draws from, stays the same).
  std::vector<double> noisy;
  std::optional<Rng> noise_rng;
  if (options.feedback_noise > 0.0) {
    noise_rng.emplace(derive_seed(seed, 0x401eULL));
    noisy = p.judgement;
    for (double& u : noisy) u += options.feedback_noise * standard_normal(*noise_rng);
  }
  const std::vector<double>& perceived = noisy.empty() ? p.judgement : noisy;
  std::optional<Eigen::VectorXd> phi_bar;
  std::optional<double> u_bar;
  std::string kind = feedback_model_name(options.feedback);
  FeedbackModel model = options.feedback;
  if (model == FeedbackModel::kMixed) {
    if (const auto choice =
            user_feedback(FeedbackModel::kClickOneFromFive, order, perceived, rng, options.feedback_margin)) {
      phi_bar = p.phi->row(static_cast<Eigen::Index>(*choice)).transpose();
      u_bar = p.judgement[*choice];
      kind = "click-one-from-5";
    } else {
      model = FeedbackModel::kWaypointCorrection;
    }
  }
  if (model == FeedbackModel::kWaypointCorrection) {
    kind = "waypoint-correction";
    std::function<double(const Trajectory&)> score_new;
    std::vector<double> judged;  // the user's judgement of each correction it scored, in order
    if (options.user && options.user->scores_new_trajectories())
      score_new = [&](const Trajectory& t) {
        double u = 0.0;
        {
          std::lock_guard lock(*shared.user_mutex);
          u = options.user->score(*p.scenario, {t}).front();
        }
        judged.push_back(u);
        return noise_rng ? u + options.feedback_noise * standard_normal(*noise_rng) : u;
      };
    SamplerOptions planner = options.correction;
    planner.seed = seed;
    planner.threads = 1;
    const WaypointCorrection correction =
        simulate_waypoint_correction(*p.scenario, order, perceived, score_new, planner, 3, options.feedback_margin);
    out.replan_failed = correction.replan_failed;
    if (correction.trajectory) {
      CollisionWorkspace workspace = p.scenario->world->make_workspace();
      const Eigen::VectorXd paper = trajectory_features(*p.scenario->world, *correction.trajectory, FeatureOptions{}, workspace);
      phi_bar = shared.scaling.apply(
          extend_features(paper.transpose(), p.scenario->scene, {*correction.trajectory}, options.features).row(0).transpose());
      // Its score is the judgement, not what the user saw.
      if (correction.scored) u_bar = judged[*correction.scored];
    }
  } else if (model == FeedbackModel::kApproximateArgmaxRobot) {
    std::size_t best = drawn.front();
    for (const std::size_t c : drawn)
      if (perceived[c] > perceived[best]) best = c;
    if (best != top && perceived[best] > perceived[top] + options.feedback_margin) {
      phi_bar = p.phi->row(static_cast<Eigen::Index>(best)).transpose();
      u_bar = p.judgement[best];
    }
  } else if (model != FeedbackModel::kMixed) {
    if (const auto choice = user_feedback(model, order, perceived, rng, options.feedback_margin)) {
      phi_bar = p.phi->row(static_cast<Eigen::Index>(*choice)).transpose();
      u_bar = p.judgement[*choice];
    }
  }
  if (phi_bar) {
    learner.update({p.set.context, p.phi->row(static_cast<Eigen::Index>(top)).transpose(), *phi_bar, kind, p.phi});
    out.feedback = true;
    if (u_bar && p.best > u_top) out.alpha = (*u_bar - u_top) / (std::max(p.best, *u_bar) - u_top);
    out.alpha_all = out.alpha;
    out.gain = u_bar ? std::optional<double>(*u_bar - u_top) : std::nullopt;
    if (u_bar) out.gap = std::max(p.best, *u_bar) - u_top;
  }
  if (!phi_bar && p.best > u_top) out.alpha_all = 0.0;
  return out;
}

}  // namespace coactive::eval_detail
