// The coactive command-line tool: the command line parsed (its commands registered in
// command_line.cpp) and the command chosen run. CLI11 is kept to these two files (it is slow to
// compile).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "coactive/core/error.h"
#include "command_line.h"
#include "commands.h"
#include "errors.h"

namespace {

std::vector<std::filesystem::path> environment_package_paths() {
  std::vector<std::filesystem::path> paths;
  if (const char* value = std::getenv("COACTIVE_PACKAGE_PATH")) {
    std::stringstream stream(value);
    std::string entry;
    while (std::getline(stream, entry, ':'))
      if (!entry.empty()) paths.emplace_back(entry);
  }
  return paths;
}

/// Runs the command chosen (the main job without one); its errors reported as the tool
/// reports them.
int run_command(coactive::cli::CommandLine& line) {
  using namespace coactive;
  const cli::CommonOptions& common = line.common;
  try {
    if (*line.check) return cli::run_scene_check(line.check_options, common);
    if (*line.sample) return cli::run_sample(line.sample_options, common);
    if (*line.bench_sample) return cli::run_bench_sample(line.bench_sample_options, common);
    if (*line.bench_serve) return cli::run_bench_serve(line.bench_serve_options, common);
    if (*line.bench_load) return cli::run_bench_load(line.bench_load_options, common);
    if (*line.bench_restart) return cli::run_bench_restart(line.bench_restart_options, common);
    if (*line.serve) return cli::run_serve(line.serve_options, common);
    if (*line.feature_table) return cli::run_feature_table(line.table_markdown, common);
    if (*line.eval) return cli::run_eval(line.eval_options, common);
    if (*line.experiment) {
      return cli::run_experiment_command(line.experiment_options, common);
    }
    if (*line.report) return cli::run_report(line.report_options, common);
    if (*line.dataset_build) return cli::run_dataset_build(line.dataset_options, common);
    if (*line.dataset_featurize) return cli::run_dataset_featurize(line.featurize_directory, common);
    if (*line.train) {
      line.train_options.mmp_c_grid = {line.train_mmp_c};
      return cli::run_train(line.train_options, line.train_out, common);
    }
    if (*line.rank) return cli::run_rank(line.rank_options, common);
    if (*line.explain) return cli::run_explain(line.explain_options, common);
    if (*line.features) {
      if (line.features_options.trajectories_file.empty())
        throw InputError("", "--trajectories",
                         "features needs a trajectory set (and its scene, unless the set names a built-in one)");
      return cli::run_features(line.features_options, common);
    }
    if (*line.suite_list) return cli::run_suite_list(line.suite_list_options, common);
    if (*line.suite_scenes) return cli::run_suite_scenes(line.suite_scenes_options, common);
    if (*line.info) return cli::run_robot_info(line.info_selection, common);
    if (*line.fk) return cli::run_fk(line.fk_selection, line.joint_values, common);
    return cli::run_main_job(line.run_options, common);
  } catch (const InputError& e) {
    return cli::report_input_error(common.json, e);
  } catch (const std::exception& e) {
    return cli::report_error(common.json, ExitCode::kInternal, "", "", e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace coactive;
  CLI::App app{
      "coactive: teach a robot arm how you like objects moved, by coactive feedback.\n"
      "Without a command it runs the main job on the built-in default scene."};
  app.set_version_flag("--version", "coactive 0.1.0");
  app.require_subcommand(0, 1);
  cli::CommandLine line;
  cli::add_commands(app, line);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // --json may be given and the parse still fail (on another argument): honour it.
    for (int i = 1; i < argc; ++i)
      if (std::string(argv[i]) == "--json") return cli::report_error(true, ExitCode::kBadInput, "", "", e.what());
    app.exit(e);
    return static_cast<int>(ExitCode::kBadInput);
  }
  // An empty --token or COACTIVE_TOKEN would read as "no token": serve knows it was given.
  line.serve_options.token_given = line.serve->count("--token") > 0 || std::getenv("COACTIVE_TOKEN") != nullptr;
  for (const auto& path : line.package_paths) line.common.package_paths.emplace_back(path);
  for (const auto& path : environment_package_paths()) line.common.package_paths.push_back(path);

  const int code = run_command(line);
  // Output that could not be written (a full disk, a closed pipe) is a failure, not a success.
  std::cout.flush();
  if (!std::cout) {
    cli::report_error(line.common.json, ExitCode::kInternal, "", "", "cannot write the standard output");
    return code == 0 ? static_cast<int>(ExitCode::kInternal) : code;
  }
  return code;
}
