// Feature sets beside the paper's: derived from the paper's phi and the trajectory's motion
// summary, so they need no collision query of their own.
#include "coactive/features/feature_sets.h"

#include "coactive/core/error.h"

namespace coactive {

namespace {
constexpr Eigen::Index kMotionCount = 3;
}  // namespace

FeatureSet parse_feature_set(const std::string& name, const std::string& field) {
  if (name == "paper") return FeatureSet::kPaper;
  if (name == "task-conditioned") return FeatureSet::kTaskConditioned;
  throw InputError("", field, "unknown feature set '" + name + "' (expected paper or task-conditioned)");
}

const char* feature_set_name(FeatureSet set) { return set == FeatureSet::kPaper ? "paper" : "task-conditioned"; }

std::vector<FeatureInfo> feature_table(const AttributeVocabulary& vocabulary, FeatureSet set) {
  std::vector<FeatureInfo> table = feature_table(vocabulary);
  if (set == FeatureSet::kPaper) return table;
  const std::size_t environment_begin = object_feature_count(vocabulary);
  std::vector<FeatureInfo> conditioned(table.begin() + static_cast<std::ptrdiff_t>(environment_begin), table.end());
  const FeatureInfo motion[kMotionCount] = {
      {0, "motion", -1, "motion.joint_length", "joint-space length of the path", "rad", "sum over segments of |q_(i+1) - q_i|"},
      {0, "motion", -1, "motion.object_length", "length of the held object's path", "m", "sum over segments of |p_(i+1) - p_i|"},
      {0, "motion", -1, "motion.duration", "duration of the trajectory", "s", "t of the last waypoint"}};
  for (const FeatureInfo& m : motion) {
    table.push_back(m);
    conditioned.push_back(m);
  }
  for (const std::string& attribute : vocabulary.names())
    for (const FeatureInfo& f : conditioned) {
      FeatureInfo copy = f;
      copy.group = "held-" + attribute;
      copy.name = "held-" + attribute + "." + f.name;
      copy.meaning = f.meaning + ", when the held object is '" + attribute + "' (else 0)";
      copy.computation = "l^" + attribute + " x (" + f.computation + ")";
      table.push_back(copy);
    }
  for (std::size_t i = 0; i < table.size(); ++i) table[i].index = i;
  return table;
}

Eigen::MatrixXd extend_features(const Eigen::MatrixXd& paper_rows, const Scene& scene,
                                const std::vector<Trajectory>& trajectories, FeatureSet set) {
  if (set == FeatureSet::kPaper) return paper_rows;
  const Eigen::Index paper = paper_rows.cols();
  const auto environment_begin = static_cast<Eigen::Index>(object_feature_count(scene.vocabulary));
  const Eigen::Index shared = paper - environment_begin + kMotionCount;  // phi_E and the motion features
  const auto attributes = static_cast<Eigen::Index>(scene.vocabulary.names().size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(paper_rows.rows(), paper + kMotionCount + attributes * shared);
  out.leftCols(paper) = paper_rows;
  for (Eigen::Index r = 0; r < paper_rows.rows(); ++r) {
    const Trajectory& t = trajectories[static_cast<std::size_t>(r)];
    out(r, paper) = t.joint_length;
    out(r, paper + 1) = t.object_length;
    out(r, paper + 2) = t.duration;
  }
  Eigen::MatrixXd block(paper_rows.rows(), shared);
  block.leftCols(paper - environment_begin) = paper_rows.rightCols(paper - environment_begin);
  block.rightCols(kMotionCount) = out.middleCols(paper, kMotionCount);
  for (Eigen::Index a = 0; a < attributes; ++a)
    if (scene.manipulated.attributes & (AttributeMask{1} << a))
      out.middleCols(paper + kMotionCount + a * shared, shared) = block;
  return out;
}

std::optional<FeatureSet> feature_set_of(const std::vector<std::string>& names, const AttributeVocabulary& vocabulary) {
  for (const FeatureSet set : {FeatureSet::kPaper, FeatureSet::kTaskConditioned}) {
    const std::vector<FeatureInfo> table = feature_table(vocabulary, set);
    if (table.size() != names.size()) continue;
    bool same = true;
    for (std::size_t i = 0; i < names.size() && same; ++i) same = table[i].name == names[i];
    if (same) return set;
  }
  return std::nullopt;
}

std::vector<std::string> feature_names(const AttributeVocabulary& vocabulary, FeatureSet set) {
  std::vector<std::string> names;
  for (const FeatureInfo& info : feature_table(vocabulary, set)) names.push_back(info.name);
  return names;
}

FeatureSet feature_set_of_model(const nlohmann::json& model, const AttributeVocabulary& vocabulary) {
  if (!model.is_object() || !model.contains("scaling") || !model["scaling"].is_object() ||
      !model["scaling"].contains("names") || !model["scaling"]["names"].is_array())
    return FeatureSet::kPaper;
  std::vector<std::string> names;
  for (const auto& name : model["scaling"]["names"])
    if (name.is_string()) names.push_back(name.get<std::string>());
  return feature_set_of(names, vocabulary).value_or(FeatureSet::kPaper);
}

}  // namespace coactive
