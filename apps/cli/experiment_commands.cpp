// The learning experiments: dataset build and featurize, eval, experiment, report.
#include "command_support.h"

namespace coactive::cli {

namespace {

/// The user of an experiment from --user / --user-command (nothing: the labels).
std::unique_ptr<UserModel> make_user(const EvalCommandOptions& options, const Dataset* dataset = nullptr) {
  if (!options.user_command.empty() && !options.user.empty())
    throw InputError("", "--user", "give either --user or --user-command, not both");
  if (!options.user_command.empty()) return std::make_unique<ExternalUser>(options.user_command, options.user_timeout);
  if (options.user == "linear") {
    if (!dataset)
      throw InputError("", "--user", "the linear user is fitted to one dataset: use it with eval or experiment");
    return std::make_unique<LinearUser>(*dataset);
  }
  if (const auto seed = rule_user_seed(options.user)) {
    if (!dataset)
      throw InputError("", "--user", "a rule user is drawn over one dataset's features: use it with eval or experiment");
    return std::make_unique<RuleUser>(*dataset, *seed);
  }
  if (!options.user.empty()) return std::make_unique<ExpertUser>(options.user, builtin_user(options.user, "--user"));
  return nullptr;
}

/// A user by name (--population, the study users): linear, rules-N or a built-in simulated user.
std::unique_ptr<UserModel> named_user(const std::string& name, const Dataset& dataset, const std::string& field) {
  if (name == "linear") return std::make_unique<LinearUser>(dataset);
  if (const auto seed = rule_user_seed(name, field)) return std::make_unique<RuleUser>(dataset, *seed);
  return std::make_unique<ExpertUser>(name, builtin_user(name, field));
}

/// The users of --population.
std::vector<std::unique_ptr<UserModel>> make_population(const EvalCommandOptions& options, const Dataset& dataset) {
  std::vector<std::unique_ptr<UserModel>> out;
  for (const std::string& name : options.population) {
    if (name == options.user)
      throw InputError("", "--population", "'" + name + "' is the user itself: a population prior is other people's feedback");
    out.push_back(named_user(name, dataset, "--population"));
  }
  return out;
}

/// The suite's simulated study users (docs/expert.md): h1, h2 on household, g1 .. g5 on
/// grocery, none on other datasets.
std::vector<std::unique_ptr<UserModel>> study_users(const Dataset& dataset) {
  std::vector<std::string> names;
  if (dataset.name == "household") names = {"h1", "h2"};
  if (dataset.name == "grocery") names = {"g1", "g2", "g3", "g4", "g5"};
  std::vector<std::unique_ptr<UserModel>> out;
  for (const std::string& name : names) out.push_back(named_user(name, dataset, "--user"));
  return out;
}

std::vector<UserModel*> pointers(const std::vector<std::unique_ptr<UserModel>>& users) {
  std::vector<UserModel*> out;
  for (const auto& u : users) out.push_back(u.get());
  return out;
}

EvalOptions base_eval_options(const EvalCommandOptions& options, UserModel* user) {
  EvalOptions eval;
  eval.iterations = options.iterations;
  eval.seed = options.seed;
  eval.seeds = options.seeds;
  eval.protocol = options.protocol;
  eval.test_split = options.split;
  eval.mmp_c_grid = options.mmp_c_grid;
  eval.threads = options.threads;
  eval.user = user;
  eval.feedback_noise = options.feedback_noise;
  eval.feedback_margin = options.feedback_margin;
  eval.pretraining = options.pretraining;
  eval.shuffle_labels = options.shuffle_labels;
  eval.features = parse_feature_set(options.features);
  eval.target_ndcg1 = options.target_ndcg1;
  return eval;
}

// The text of --discussion, read before the runs so that a bad path fails at once.
std::string read_discussion(const std::string& path) {
  if (path.empty()) return "";
  std::string out = read_text_file(path, "--discussion", "a Markdown file");
  if (!out.empty() && out.back() != '\n') out += '\n';
  return out;
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, text, "--out");
}

/// Runs one experiment and writes <dir>/<name>.json and its figures.
ExperimentOutput experiment_to(const std::string& name, const Dataset& dataset, const EvalOptions& base,
                               const std::filesystem::path& dir, const std::string& prefix, RunCache* cache = nullptr) {
  ExperimentOutput out = run_experiment(name, dataset, base, cache);
  std::filesystem::create_directories(dir);
  write_text_file(dir / (prefix + name + ".json"), out.data.dump(2) + "\n");
  for (const auto& [stem, figure] : out.figures) write_text_file(dir / (prefix + stem + ".svg"), render_svg(figure));
  if (!prefix.empty()) {
    // Figure links in the Markdown name the prefixed files.
    for (const auto& [stem, figure] : out.figures) {
      const std::string from = "(" + stem + ".svg)", to = "(" + prefix + stem + ".svg)";
      for (auto at = out.markdown.find(from); at != std::string::npos; at = out.markdown.find(from, at + to.size()))
        out.markdown.replace(at, from.size(), to);
    }
  }
  return out;
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

}  // namespace

int run_dataset_build(const DatasetBuildCommandOptions& options, const CommonOptions& common) {
  if (options.out.empty()) throw InputError("", "--out", "name the directory to write the dataset into");
  const Suite suite = make_suite(options.suite, options.seed);
  const SimulatedExpert expert(builtin_user(options.labeller, "--labeller"));
  // Each scene's labels draw from a generator seeded by the build seed and the scene's name.
  const Labeller labeller = [&](const Scene& scene, const CollisionWorld& world, const std::vector<Trajectory>& candidates) {
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the name
    for (const unsigned char c : scene.name) h = (h ^ c) * 1099511628211ULL;
    Rng rng(derive_seed(derive_seed(options.seed, 0x1abe11e5ULL), h));
    return expert.label(scene, world, candidates, rng);
  };
  DatasetBuildOptions build;
  build.candidates = options.candidates;
  build.seed = options.seed;
  build.tasks = options.tasks;
  build.sampler.threads = options.threads;
  // Only the deterministic budgets (validity checks per attempt, attempts per scenario) end
  // sampling, so the same seed gives the same dataset on a loaded or a slow machine.
  build.sampler.time_per_trajectory = 600.0;
  build.sampler.time_budget = 36000.0;
  Progress bar(!options.quiet && !common.json, "dataset " + options.suite);
  const DatasetBuildReport report = build_dataset(
      suite, build, labeller, options.out,
      [&bar](std::size_t done, std::size_t total, const ScenarioBuildResult&) { bar(done, total); });
  bar.finish();
  std::size_t short_count = 0;
  nlohmann::json shortfalls = nlohmann::json::array();
  for (const ScenarioBuildResult& r : report.scenarios)
    if (r.found < r.wanted) {
      ++short_count;
      shortfalls.push_back({{"task", r.task}, {"scenario", r.scenario}, {"found", r.found}, {"wanted", r.wanted},
                            {"included", r.included}, {"message", r.message}});
      std::cerr << "warning: " << r.task << "/" << r.scenario << ": " << r.found << " of " << r.wanted << " candidates"
                << (r.included ? "" : " (left out)") << (r.message.empty() ? "" : ": " + r.message) << "\n";
    }
  for (const std::string& task : report.excluded_tasks) std::cerr << "warning: task " << task << " left out\n";
  const std::size_t tasks_written = (options.tasks.empty() ? suite.tasks.size() : options.tasks.size()) - report.excluded_tasks.size();
  if (common.json) {
    std::cout << nlohmann::json{{"suite", options.suite},     {"out", options.out},
                                {"seed", options.seed},       {"labeller", options.labeller},
                                {"scenarios", report.scenarios.size()}, {"trajectories", report.trajectories},
                                {"tasks", tasks_written},     {"excluded_tasks", report.excluded_tasks},
                                {"short_scenarios", shortfalls}, {"seconds", report.seconds}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "dataset " << options.suite << " -> " << options.out << ": " << tasks_written << " tasks, "
              << report.scenarios.size() << " scenarios, " << report.trajectories << " labelled trajectories ("
              << options.labeller << "), seed " << options.seed << ", " << std::fixed << std::setprecision(1)
              << report.seconds << " s" << (short_count ? ", " + std::to_string(short_count) + " scenarios short" : "")
              << "\n";
  }
  if (tasks_written > 0) {
    // The features beside the dataset, for eval and for Python (numpy.load).
    Dataset written = read_dataset(options.out, common.package_paths);
    featurize_dataset(written);
    write_feature_arrays(written);
  }
  return tasks_written == 0 ? static_cast<int>(ExitCode::kInfeasible) : 0;
}

int run_dataset_featurize(const std::string& directory, const CommonOptions& common) {
  Dataset dataset = read_dataset(directory, common.package_paths);
  const auto started = std::chrono::steady_clock::now();
  featurize_dataset(dataset);
  write_feature_arrays(dataset);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::size_t rows = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) rows += s.trajectories.size();
  const std::size_t dims = feature_table(dataset.vocabulary).size();
  if (common.json)
    std::cout << nlohmann::json{{"dataset", directory}, {"rows", rows}, {"features", dims}, {"seconds", seconds},
                                {"files", {"features.npy", "labels.npy", "features.json"}}}
                     .dump(2)
              << "\n";
  else
    std::cout << "features of " << rows << " candidates (" << dims << " each) written to " << directory
              << "/features.npy, labels.npy and features.json (" << std::fixed << std::setprecision(1) << seconds << " s)\n";
  return 0;
}

namespace {

/// `experiment carry-over` on several datasets of one suite (built with different seeds): each
/// into OUT/<dataset directory name>/, then the spread over the datasets of every row's mean
/// nDCG@1 (OUT/carry-over-datasets.md and .json).
int carry_over_over_datasets(const ExperimentCommandOptions& options, const CommonOptions& common) {
  const auto user = make_user(options.eval);
  std::vector<ExperimentOutput> outputs;
  std::vector<std::string> names;
  std::string suite;
  for (const std::string& dir : options.datasets) {
    Dataset dataset = read_dataset(dir, common.package_paths);
    if (!suite.empty() && dataset.name != suite)
      throw InputError(dir, "--dataset", "is of suite '" + dataset.name + "', the first of '" + suite + "': one suite at a time");
    suite = dataset.name;
    featurize(dataset);
    EvalOptions base = base_eval_options(options.eval, user.get());
    Progress bar(!options.eval.quiet, std::filesystem::path(dir).filename().string());
    base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
    names.push_back(std::filesystem::path(dir).filename().string());
    outputs.push_back(experiment_to("carry-over", dataset, base, std::filesystem::path(options.out) / names.back(), ""));
    bar.finish();
  }
  std::ostringstream md;
  md << "### Carry-over on " << outputs.size() << " datasets of suite `" << suite << "`\n\nDatasets:";
  for (const auto& n : names) md << " `" << n << "`";
  md << " (each built with its own seed: other scenes, candidates and labels), " << options.eval.seeds
     << " seed(s) each. Mean nDCG@1 over the iterations per dataset, then the mean and sample standard deviation over "
        "the datasets; the control's mean beside it.\n\n";
  nlohmann::json data = {{"suite", suite}, {"datasets", names}, {"tables", nlohmann::json::object()}};
  const std::vector<std::pair<std::string, std::string>> tables = {
      {"held_out", "Held-out, untrained"}, {"cross_task", "Cross-task (t = 0 in brackets)"}, {"fresh_pool", "Fresh pool, untrained"},
      {"held_out_noisy", "Held-out, untrained, a noisy and indifferent user"}};
  for (const auto& [key, title] : tables) {
    md << "**" << title << "**\n\n| learner |";
    for (const auto& n : names) md << " " << n << " |";
    md << " mean +- sd | control: mean |\n|---|";
    for (std::size_t i = 0; i < names.size() + 2; ++i) md << "---|";
    md << "\n";
    const auto& first = outputs.front().data[key];
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t r = 0; r < first.size(); ++r) {
      std::vector<double> values, initial, controls;
      for (const ExperimentOutput& o : outputs) {
        values.push_back(o.data[key][r]["mean_ndcg1"].get<double>());
        initial.push_back(o.data[key][r]["initial_ndcg1"].get<double>());
        controls.push_back(o.data[key][r]["control"]["mean_ndcg1"].get<double>());
      }
      auto mean = [](const std::vector<double>& v) {
        double sum = 0.0;
        for (const double x : v) sum += x;
        return sum / static_cast<double>(v.size());
      };
      const double m = mean(values);
      double var = 0.0;
      for (const double x : values) var += (x - m) * (x - m);
      const double sd = values.size() > 1 ? std::sqrt(var / static_cast<double>(values.size() - 1)) : 0.0;
      md << "| " << first[r]["label"].get<std::string>() << " |";
      for (std::size_t d = 0; d < values.size(); ++d) {
        md << " " << fixed(values[d]);
        if (key == "cross_task") md << " (" << fixed(initial[d]) << ")";
        md << " |";
      }
      md << " " << fixed(m) << " +- " << fixed(sd) << " | " << fixed(mean(controls)) << " |\n";
      rows.push_back({{"label", first[r]["label"]}, {"mean_ndcg1", values}, {"initial_ndcg1", initial},
                      {"control_mean_ndcg1", controls}, {"mean", m}, {"sd", sd}});
    }
    std::vector<double> chance;
    for (const ExperimentOutput& o : outputs) chance.push_back(o.data[key][0]["chance_ndcg1"].get<double>());
    md << "| chance |";
    for (const double c : chance) md << " " << fixed(c) << " |";
    md << " | |\n\n";
    data["tables"][key] = rows;
  }
  write_text_file(std::filesystem::path(options.out) / "carry-over-datasets.md", md.str());
  write_text_file(std::filesystem::path(options.out) / "carry-over-datasets.json", data.dump(2) + "\n");
  if (common.json)
    std::cout << data.dump(2) << "\n";
  else
    std::cout << md.str();
  return 0;
}

}  // namespace

int run_experiment_command(const ExperimentCommandOptions& options, const CommonOptions& common) {
  if (options.name == "carry-over" && options.datasets.size() > 1) return carry_over_over_datasets(options, common);
  if (options.datasets.size() > 1)
    throw InputError("", "--dataset", "experiment " + options.name + " takes one dataset (carry-over takes several of one suite)");
  Dataset dataset = read_dataset(options.datasets.front(), common.package_paths);
  featurize(dataset);
  const auto user = make_user(options.eval, &dataset);
  EvalOptions base = base_eval_options(options.eval, user.get());
  const auto study = study_users(dataset);
  base.study_users = pointers(study);
  Progress bar(!options.eval.quiet, options.name);
  base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  const ExperimentOutput out = experiment_to(options.name, dataset, base, options.out, "");
  bar.finish();
  if (common.json)
    std::cout << out.data.dump(2) << "\n";
  else
    std::cout << out.markdown;
  return 0;
}

int run_report(const ExperimentCommandOptions& options, const CommonOptions& common) {
  const auto started = std::chrono::steady_clock::now();
  const std::string discussion = read_discussion(options.discussion);
  const std::filesystem::path markdown_path = options.out;
  const std::filesystem::path figures =
      options.figures.empty() ? markdown_path.parent_path() / "results" : std::filesystem::path(options.figures);
  const auto user = make_user(options.eval);
  std::ostringstream md;
  std::string relative = std::filesystem::relative(figures, markdown_path.parent_path().empty() ? "." : markdown_path.parent_path())
                             .generic_string();
  for (const std::string& dir : options.datasets) {
    Dataset dataset = read_dataset(dir, common.package_paths);
    featurize(dataset);
    md << "## Suite `" << dataset.name << "`\n\n";
    RunCache cache;
    const auto study = study_users(dataset);
    for (const std::string& name : experiment_names()) {
      EvalOptions base = base_eval_options(options.eval, user.get());
      base.study_users = pointers(study);
      if (name == "carry-over") base.seeds = options.carry_over_seeds;
      Progress bar(!options.eval.quiet, dataset.name + " " + name);
      base.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
      ExperimentOutput out = experiment_to(name, dataset, base, figures, dataset.name + "-", &cache);
      bar.finish();
      std::string text = out.markdown;
      const std::string from = "](" + dataset.name + "-", to = "](" + relative + "/" + dataset.name + "-";
      for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
      md << text;
      if (!common.json && !options.eval.quiet) std::cerr << dataset.name << ": " << name << " done\n";
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::ostringstream head;
  head << "# Results\n\nRegenerated by `coactive report";
  for (const auto& d : options.datasets) head << " --dataset " << std::filesystem::path(d).filename().string();
  head << " --seed " << options.eval.seed << " --seeds " << options.eval.seeds << " --iterations " << options.eval.iterations
       << " --carry-over-seeds " << options.carry_over_seeds << " --protocol " << options.eval.protocol;
  if (options.eval.feedback_noise > 0.0) head << " --feedback-noise " << options.eval.feedback_noise;
  if (options.eval.feedback_margin > 0.0) head << " --feedback-margin " << options.eval.feedback_margin;
  if (!options.discussion.empty())
    head << " --discussion " << std::filesystem::path(options.discussion).filename().string();
  head << "` (all of it, datasets included: `scripts/results.sh " << options.eval.seed << "`). Machine: " << machine_description() << ". Time taken: " << std::fixed << std::setprecision(0) << seconds
       << " s. Protocol (" << options.eval.protocol << "): [protocol.md](protocol.md); experiments: [experiments.md](experiments.md)."
       << (discussion.empty() ? "" : " The discussion of these results follows the tables.") << "\n\n";
  write_text_file(markdown_path, head.str() + md.str() + (discussion.empty() ? "" : "\n" + discussion));
  if (common.json)
    std::cout << nlohmann::json{{"out", markdown_path.string()}, {"figures", figures.string()}, {"seconds", seconds}}.dump(2)
              << "\n";
  else
    std::cout << "wrote " << markdown_path.string() << " and the figures in " << figures.string() << " (" << std::fixed
              << std::setprecision(0) << seconds << " s)\n";
  return 0;
}

/// eval's JSON output (docs/cli.md).
nlohmann::json eval_json(const EvalCommandOptions& options, const Dataset& dataset, const EvalOptions& eval,
                         const EvalResult& result, bool user) {
  nlohmann::json by_category = nlohmann::json::object();
  for (const auto& [category, means] : result.by_category)
    by_category[category] = {{"mean_ndcg1", means.first}, {"mean_ndcg3", means.second}};
  nlohmann::json per_seed = nlohmann::json::array();
  for (const auto& [seed, means] : result.per_seed)
    per_seed.push_back({{"seed", seed}, {"mean_ndcg1", means.first}, {"mean_ndcg3", means.second}});
  nlohmann::json out = {{"dataset", dataset.name},
                        {"learner", options.learner},
                        {"feedback", options.feedback},
                        {"setting", options.setting},
                        {"protocol", options.protocol},
                        {"split", options.split.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.split)},
                        {"user", user ? (options.user.empty() ? "external" : options.user) : "labels"},
                        {"population", options.population},
                        {"feedback_noise", options.feedback_noise},
                        {"feedback_margin", options.feedback_margin},
                        {"iterations", options.iterations},
                        {"seed", options.seed},
                        {"seeds", options.seeds},
                        {"ndcg1", result.ndcg1},
                        {"ndcg3", result.ndcg3},
                        {"ndcg1_std", result.ndcg1_std},
                        {"ndcg3_std", result.ndcg3_std},
                        {"mean_ndcg1", result.mean_ndcg1},
                        {"mean_ndcg3", result.mean_ndcg3},
                        {"by_category", by_category},
                        {"regret", result.regret},
                        {"feedbacks", result.feedbacks},
                        {"rounds", result.rounds},
                        {"initial_ndcg1", result.initial_ndcg1},
                        {"initial_ndcg3", result.initial_ndcg3},
                        {"chance_ndcg1", result.chance_ndcg1},
                        {"chance_ndcg3", result.chance_ndcg3},
                        {"mean_ndcg1_std", result.mean_ndcg1_std},
                        {"mean_ndcg3_std", result.mean_ndcg3_std},
                        {"shuffle_labels", options.shuffle_labels},
                        {"features", options.features},
                        {"teaching_effort", {{"target_ndcg1", options.target_ndcg1},
                                             {"sequences", result.sequences},
                                             {"reached", result.sequences_reaching_target},
                                             {"mean_feedbacks", result.sequences_reaching_target > 0
                                                                    ? nlohmann::json(static_cast<double>(result.feedbacks_to_target_sum) /
                                                                                     static_cast<double>(result.sequences_reaching_target))
                                                                    : nlohmann::json(nullptr)}}},
                        {"pretraining", options.setting == "pretrained" ? nlohmann::json(pretraining_tasks(eval))
                                                                        : nlohmann::json(nullptr)},
                        {"corrections_failed", result.corrections_failed},
                        {"per_seed", per_seed}};
  if (const auto& ref = result.regret_reference) out["regret_reference"] = regret_reference_to_json(*ref);
  if (const auto& h = result.hindsight)
    out["hindsight"] = {{"grid", h->grid}, {"mean_ndcg1", h->mean_ndcg1}, {"mean_ndcg3", h->mean_ndcg3}, {"picked_c", h->picked}};
  return out;
}

int run_eval(const EvalCommandOptions& options, const CommonOptions& common) {
  Dataset dataset = read_dataset(options.dataset, common.package_paths);
  featurize(dataset);
  const std::unique_ptr<UserModel> user = make_user(options, &dataset);
  EvalOptions eval = base_eval_options(options, user.get());
  const auto population = make_population(options, dataset);
  eval.population = pointers(population);
  eval.learner = options.learner;
  eval.feedback = parse_feedback_model(options.feedback);
  eval.setting = options.setting;
  Progress bar(!options.quiet, "eval");
  eval.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  const EvalResult result = run_evaluation(dataset, eval);
  bar.finish();
  if (common.json) {
    std::cout << eval_json(options, dataset, eval, result, user != nullptr).dump(2) << "\n";
    return 0;
  }

  std::cout << "eval " << dataset.name << ": " << options.learner << ", " << options.feedback << ", " << options.setting
            << ", " << options.protocol << " protocol, " << dataset.tasks.size() << " tasks, seed " << options.seed;
  if (options.seeds > 1) std::cout << " (" << options.seeds << " seeds, mean +- sd)";
  if (options.features != "paper") std::cout << ", " << options.features << " features";
  if (options.shuffle_labels) std::cout << ", labels shuffled within each scenario (the control)";
  if (!options.population.empty()) {
    std::cout << ", pre-trained by the population";
    for (const std::string& name : options.population) std::cout << " " << name;
  }
  std::cout << "\niteration   nDCG@1   nDCG@3   regret\n";
  std::cout << std::setw(9) << 0 << std::setw(9) << fixed(result.initial_ndcg1) << std::setw(9)
            << fixed(result.initial_ndcg3) << "        -   (before any feedback)\n";
  for (std::size_t i = 0; i < result.ndcg1.size(); ++i) {
    std::cout << std::setw(9) << i + 1 << std::setw(9) << fixed(result.ndcg1[i]) << std::setw(9) << fixed(result.ndcg3[i])
              << std::setw(9) << fixed(result.regret[i]);
    if (options.seeds > 1) std::cout << "   +-" << fixed(result.ndcg1_std[i]) << " +-" << fixed(result.ndcg3_std[i]);
    std::cout << "\n";
  }
  std::cout << "mean      " << std::setw(8) << fixed(result.mean_ndcg1) << std::setw(9) << fixed(result.mean_ndcg3)
            << "   over iterations 1.." << result.ndcg1.size();
  if (options.seeds > 1) std::cout << " (+-" << fixed(result.mean_ndcg1_std) << " +-" << fixed(result.mean_ndcg3_std) << " over seeds)";
  std::cout << "\nchance    " << std::setw(8) << fixed(result.chance_ndcg1) << std::setw(9) << fixed(result.chance_ndcg3)
            << "   a uniformly random ranking\n"
            << "feedbacks given " << result.feedbacks << " in " << result.rounds << " iterations\n"
            << "nDCG@1 >= " << fixed(options.target_ndcg1) << " reached by " << result.sequences_reaching_target << " of "
            << result.sequences << " learning sequences";
  if (result.sequences_reaching_target > 0)
    std::cout << ", after " << fixed(static_cast<double>(result.feedbacks_to_target_sum) / static_cast<double>(result.sequences_reaching_target))
              << " feedbacks on average";
  std::cout << "\n";
  for (const auto& [category, means] : result.by_category)
    std::cout << std::left << std::setw(14) << category << std::right << fixed(means.first) << "    " << fixed(means.second)
              << "\n";
  if (const auto& h = result.hindsight) {
    std::cout << "MMP-online C in hindsight (mean nDCG@3):";
    for (std::size_t g = 0; g < h->grid.size(); ++g) std::cout << " " << h->grid[g] << ": " << fixed(h->mean_ndcg3[g]);
    std::cout << "; picked " << h->picked << "\n";
  }
  if (result.corrections_failed > 0)
    std::cout << result.corrections_failed << " waypoint corrections could not be re-planned\n";
  if (const auto& ref = result.regret_reference; ref && !ref->curve.empty())
    std::cout << "regret reference 2C|w*|/(alpha sqrt T): C " << fixed(ref->feature_bound) << ", |w*| "
              << fixed(ref->w_star_norm) << " (linear fit R^2 " << fixed(ref->w_star_r2) << "), alpha "
              << fixed(ref->alpha) << " (" << ref->alpha_samples << " feedbacks); at T = " << ref->curve.size() << ": "
              << fixed(ref->curve.back())
              << (ref->bound.empty() ? std::string()
                                     : ", with the slack term " + fixed(ref->bound.back()) + " (mean slack " +
                                           fixed(ref->slack.back()) + ")")
              << "\n";
  return 0;
}

}  // namespace coactive::cli
