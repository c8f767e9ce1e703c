// `coactive features` and `features table`.
#include "command_support.h"

namespace coactive::cli {

int run_features(const FeaturesCommandOptions& options, const CommonOptions& common) {
  const nlohmann::json set = read_json_file(options.trajectories_file);
  SceneCommandOptions scene_options;
  scene_options.scene_file = options.scene_file;
  if (scene_options.scene_file.empty()) {
    // Without --scene: the built-in scene the set names (by its scene name).
    const std::string named = set.is_object() && set.contains("scene") && set["scene"].is_string() ? set["scene"].get<std::string>() : "";
    for (const std::string& builtin : builtin_scene_names())
      if (!named.empty() && builtin_scene(builtin).name == named) scene_options.scene_file = builtin;
    if (scene_options.scene_file.empty())
      throw InputError(options.trajectories_file, "scene",
                       named.empty() ? "the set names no scene: give --scene"
                                     : "the set names scene '" + named + "', which is not a built-in one: give --scene FILE");
  }
  const LoadedTask task(load_scene(scene_options), common);
  const std::vector<Trajectory> trajectories =
      trajectories_from_json(JsonField(set, options.trajectories_file), task.world);
  if (trajectories.empty()) throw InputError(options.trajectories_file, "trajectories", "the candidate set is empty");
  for (std::size_t i = 0; i < trajectories.size(); ++i)
    if (trajectories[i].waypoints.size() < 3)
      throw InputError(options.trajectories_file, "trajectories[" + std::to_string(i) + "].waypoints",
                       "features need at least 3 waypoints");
  const auto table = feature_table(task.scene.vocabulary);
  std::vector<std::string> names;
  for (const auto& f : table) names.push_back(f.name);
  FeatureOptions feature_options;
  feature_options.edge_distance = options.edge_distance;
  feature_options.distance_cap = options.distance_cap;
  const Eigen::MatrixXd raw = candidate_features(task.world, trajectories, feature_options, options.threads);
  nlohmann::json out = {{"scene", task.scene.name},
                        {"names", names},
                        {"raw", options.raw},
                        {"options", {{"edge_distance", options.edge_distance}, {"distance_cap", options.distance_cap}}}};
  Eigen::MatrixXd values = raw;
  if (!options.raw && !trajectories.empty()) {
    FeatureScaling scaling;
    if (options.scaling_file.empty()) {
      scaling = FeatureScaling::fit(raw, names);
    } else {
      const nlohmann::json saved = read_json_file(options.scaling_file);
      scaling = FeatureScaling::from_json(JsonField(saved, options.scaling_file), names);
    }
    values = scaling.apply_rows(raw);
    out["scaling"] = scaling.to_json();
  }
  nlohmann::json vectors = nlohmann::json::object();
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Eigen::VectorXd row = values.row(static_cast<Eigen::Index>(i)).transpose();
    vectors[trajectories[i].id] = std::vector<double>(row.data(), row.data() + row.size());
  }
  out["features"] = vectors;
  if (options.out.empty()) {
    std::cout << out.dump(common.json ? 2 : -1) << "\n";
  } else {
    write_json_file(options.out, out);
  }
  return 0;
}

int run_feature_table(bool markdown, const CommonOptions& common) {
  const auto table = feature_table(AttributeVocabulary::default_vocabulary());
  if (common.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& f : table)
      rows.push_back({{"index", f.index}, {"group", f.group}, {"part", f.part}, {"name", f.name}, {"meaning", f.meaning},
                      {"unit", f.unit}, {"computation", f.computation}});
    std::cout << rows.dump(2) << "\n";
    return 0;
  }
  if (markdown) std::cout << "| index | group | part | name | meaning | unit | computed as |\n|---|---|---|---|---|---|---|\n";
  for (const auto& f : table) {
    const std::string part = f.part < 0 ? "all" : std::to_string(f.part);
    if (markdown)
      std::cout << "| " << f.index << " | " << f.group << " | " << part << " | `" << f.name << "` | " << f.meaning << " | "
                << f.unit << " | " << f.computation << " |\n";
    else
      std::cout << std::setw(4) << f.index << "  " << std::left << std::setw(20) << f.group << std::setw(5) << part
                << f.name << std::right << "\n";
  }
  return 0;
}

}  // namespace coactive::cli
