// Saved models: train, rank and explain.
#include "command_support.h"

#include "coactive/learning/factory.h"
#include "coactive/learning/kernel_learner.h"

namespace coactive::cli {

namespace {

/// A saved model with its scaling and the feature set its scaling's names are of.
struct SavedModel {
  std::unique_ptr<Learner> learner;
  FeatureScaling scaling;
  FeatureSet set = FeatureSet::kPaper;
};

SavedModel read_saved_model(const Scene& scene, const std::string& model_file) {
  const nlohmann::json saved = read_json_file(model_file);
  SavedModel out;
  out.set = feature_set_of_model(saved, scene.vocabulary);
  const std::vector<std::string> names = feature_names(scene.vocabulary, out.set);
  out.learner = load_any_model(JsonField(saved, model_file), names, out.scaling);
  return out;
}

}  // namespace

/// Scores of a candidate set by a saved model or a baseline ranking.
Eigen::VectorXd rank_scores(const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& trajectories,
                            const std::string& model_file, const std::string& learner, std::string& used) {
  const Eigen::MatrixXd raw = candidate_features(world, trajectories, FeatureOptions{});
  if (!model_file.empty()) {
    SavedModel saved = read_saved_model(scene, model_file);
    const auto& model = saved.learner;
    const FeatureScaling& scaling = saved.scaling;
    const FeatureSet set = saved.set;
    used = model->name() + " (" + model_file + ")";
    const Eigen::MatrixXd phi = scaling.apply_rows(extend_features(raw, scene, trajectories, set));
    for (Eigen::Index i = 0; i < phi.rows(); ++i)
      if (!phi.row(i).allFinite())
        throw InputError(model_file, "scaling",
                         "the scaled features of trajectory '" + trajectories[static_cast<std::size_t>(i)].id +
                             "' are not finite numbers (its scale factors are too large)");
    const Eigen::VectorXd scores = model->score(CandidateSet{scene.name, phi, &trajectories, &scene, &world});
    for (Eigen::Index i = 0; i < scores.size(); ++i)
      if (!std::isfinite(scores[i]))
        throw InputError(model_file, "parameters.w",
                         "the model's score of trajectory '" + trajectories[static_cast<std::size_t>(i)].id +
                             "' is not a finite number (its weights or scaling are too large)");
    return scores;
  }
  used = learner;
  const CandidateSet set{scene.name, raw, &trajectories, &scene, &world};
  if (learner == "geometric") return GeometricRanker().score(set);
  return ManualRanker().score(set);
}

int run_train(const EvalCommandOptions& options, const std::string& out, const CommonOptions& common) {
  Dataset dataset = read_dataset(options.dataset, common.package_paths);
  featurize(dataset);
  EvalOptions eval;
  eval.learner = options.learner;
  eval.feedback = parse_feedback_model(options.feedback);
  eval.iterations = options.iterations;
  eval.seed = options.seed;
  eval.mmp_c_grid = options.mmp_c_grid;
  eval.features = parse_feature_set(options.features);
  FeatureScaling scaling;
  const auto learner = train_learner(dataset, eval, scaling);
  nlohmann::json model = save_model(*learner, scaling);
  model["parameters"]["dataset"] = dataset.name;
  write_json_file(out, model);
  // What the model was learned from: TPP's updates, MMP-online's feedback events.
  nlohmann::json summary = {{"model", out}, {"learner", learner->name()}, {"tasks", dataset.tasks.size()}};
  std::string text;
  if (const auto* tpp = dynamic_cast<const TrajectoryPreferencePerceptron*>(learner.get())) {
    summary["updates"] = tpp->updates();
    text = std::to_string(tpp->updates()) + " updates from ";
  } else if (const auto* averaged = dynamic_cast<const AveragedPerceptron*>(learner.get())) {
    summary["updates"] = averaged->updates();
    text = std::to_string(averaged->updates()) + " updates from ";
  } else if (const auto* bayes = dynamic_cast<const BayesianPreferenceLearner*>(learner.get())) {
    summary["updates"] = bayes->updates();
    text = std::to_string(bayes->updates()) + " updates from ";
  } else if (const auto* kernel = dynamic_cast<const KernelPreferenceLearner*>(learner.get())) {
    summary["updates"] = kernel->belief().updates();
    text = std::to_string(kernel->belief().updates()) + " updates from ";
  } else if (const auto* mmp = dynamic_cast<const MaxMarginPlanning*>(learner.get())) {
    summary["feedbacks"] = mmp->samples();
    text = std::to_string(mmp->samples()) + " feedbacks (C = " + nlohmann::json(mmp->c()).dump() + ") from ";
  } else {
    text = "the labels of ";
  }
  if (!common.json)
    std::cout << "trained " << learner->name() << " on " << dataset.name << ": " << text << dataset.tasks.size()
              << " tasks; model written to " << out << "\n";
  else
    std::cout << summary.dump(2) << "\n";
  return 0;
}

int run_explain(const ExplainCommandOptions& options, const CommonOptions& common) {
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  const LoadedTask task(load_scene(scene_options), common);
  const nlohmann::json set = read_json_file(options.trajectories_file);
  const std::vector<Trajectory> trajectories = trajectories_from_json(JsonField(set, options.trajectories_file), task.world);
  auto find = [&](const std::string& id, const char* option) -> const Trajectory& {
    for (const Trajectory& t : trajectories)
      if (t.id == id) {
        if (t.waypoints.size() < 3) throw InputError(options.trajectories_file, option, "trajectory '" + id + "' has fewer than 3 waypoints");
        return t;
      }
    throw InputError(options.trajectories_file, option, "no trajectory '" + id + "' in the set");
  };
  const Trajectory& a = find(options.a, "--a");
  const Trajectory& b = find(options.b, "--b");
  SavedModel saved = read_saved_model(task.scene, options.model_file);
  const Eigen::VectorXd w = saved.learner->linear_weights();
  const auto* kernel = dynamic_cast<const KernelPreferenceLearner*>(saved.learner.get());
  if (w.size() == 0 && !kernel)
    throw InputError(options.model_file, "learner",
                     "a " + saved.learner->name() +
                         " model's score is not a sum over features: explain reads the linear and kernel models");
  const Eigen::MatrixXd raw = extend_features(candidate_features(task.world, {a, b}, FeatureOptions{}), task.scene, {a, b}, saved.set);
  const Eigen::MatrixXd scaled = saved.scaling.apply_rows(raw);
  const std::vector<FeatureInfo> table = feature_table(task.scene.vocabulary, saved.set);
  const PreferenceExplanation why =
      kernel ? explain_kernel_preference(*kernel, scaled.row(0).transpose(), scaled.row(1).transpose(), raw.row(0).transpose(),
                                         raw.row(1).transpose(), table)
             : explain_preference(w, scaled.row(0).transpose(), scaled.row(1).transpose(), raw.row(0).transpose(),
                                  raw.row(1).transpose(), table, saved.learner->weight_covariance());
  const std::vector<std::string> sentences = explanation_sentences(why, a.id, b.id, options.groups);
  if (common.json) {
    nlohmann::json out = {{"scene", task.scene.name}, {"model", options.model_file}, {"learner", saved.learner->name()},
                          {"features", feature_set_name(saved.set)}};
    out.update(explanation_to_json(why, a.id, b.id, options.groups));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const double difference = why.score_a - why.score_b;
  std::cout << saved.learner->name() << " (" << options.model_file << ") scores " << a.id << " " << fixed(why.score_a, 3)
            << " and " << b.id << " " << fixed(why.score_b, 3) << ": it prefers " << (difference >= 0 ? a.id : b.id) << " by "
            << fixed(std::abs(difference), 3);
  if (why.difference_deviation) std::cout << " (+-" << fixed(*why.difference_deviation, 3) << " under its belief)";
  std::cout << ".\n";
  for (const std::string& sentence : sentences) std::cout << "- " << sentence << "\n";
  if (why.groups.size() > options.groups)
    std::cout << "(" << why.groups.size() - options.groups << " smaller reason" << (why.groups.size() - options.groups > 1 ? "s" : "")
              << " left out; --groups N, or --json for all)\n";
  return 0;
}

int run_rank(const RankCommandOptions& options, const CommonOptions& common) {
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  const LoadedTask task(load_scene(scene_options), common);
  const nlohmann::json set = read_json_file(options.trajectories_file);
  // Candidates read without velocities are timed with rank's own timing options.
  check_timing_options(task.robot, options.timing);
  const std::vector<Trajectory> trajectories =
      trajectories_from_json(JsonField(set, options.trajectories_file), task.world, options.timing);
  if (trajectories.empty()) throw InputError(options.trajectories_file, "trajectories", "the candidate set is empty");
  for (std::size_t i = 0; i < trajectories.size(); ++i)
    if (trajectories[i].waypoints.size() < 3)
      throw InputError(options.trajectories_file, "trajectories[" + std::to_string(i) + "].waypoints",
                       "ranking needs at least 3 waypoints");
  std::string used;
  const Eigen::VectorXd scores = rank_scores(task.scene, task.world, trajectories, options.model_file, options.learner, used);
  const auto order = rank_by_score(scores, options.seed);
  nlohmann::json ranking = nlohmann::json::array();
  for (std::size_t r = 0; r < order.size(); ++r)
    ranking.push_back({{"rank", r + 1}, {"id", trajectories[order[r]].id}, {"score", scores[static_cast<Eigen::Index>(order[r])]}});
  if (options.format != "ranking") {  // the candidates themselves, best first, timed for a controller
    std::vector<Trajectory> ranked;
    for (const std::size_t i : order) ranked.push_back(trajectories[i]);
    write_joint_trajectories({options.format, options.out, options.timing}, task.world, ranked,
                             {{"ranker", used}, {"ranking", ranking}});
    if (common.json && !options.out.empty())
      std::cout << nlohmann::json{{"scene", task.scene.name}, {"ranker", used}, {"ranking", ranking}}.dump(2) << "\n";
    return 0;
  }
  if (common.json) {
    std::cout << nlohmann::json{{"scene", task.scene.name}, {"ranker", used}, {"ranking", ranking}}.dump(2) << "\n";
    return 0;
  }
  std::cout << "ranking of " << trajectories.size() << " candidates of " << task.scene.name << " by " << used << "\n";
  for (const auto& row : ranking)
    std::cout << std::setw(5) << row["rank"].get<std::size_t>() << "  " << std::left << std::setw(10)
              << row["id"].get<std::string>() << std::right << fixed(row["score"].get<double>(), 4) << "\n";
  return 0;
}

}  // namespace coactive::cli
