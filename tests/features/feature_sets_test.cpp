#include <gtest/gtest.h>

#include "coactive/core/scene.h"
#include "coactive/features/feature_sets.h"
#include "test_support.h"

namespace coactive {
namespace {

TEST(FeatureSets, TaskConditionedCopiesPhiEAndMotionForTheHeldAttributesOnly) {
  const Scene scene = default_scene();  // a cup of water: liquid
  const AttributeVocabulary& vocabulary = scene.vocabulary;
  const std::size_t m = vocabulary.names().size();
  const std::vector<FeatureInfo> paper = feature_table(vocabulary, FeatureSet::kPaper);
  const std::vector<FeatureInfo> conditioned = feature_table(vocabulary, FeatureSet::kTaskConditioned);
  ASSERT_EQ(paper.size(), 4 * m * m + 75);
  ASSERT_EQ(conditioned.size(), 4 * m * m + 78 * (m + 1));
  for (std::size_t i = 0; i < conditioned.size(); ++i) EXPECT_EQ(conditioned[i].index, i);
  for (std::size_t i = 0; i < paper.size(); ++i) EXPECT_EQ(conditioned[i].name, paper[i].name);
  EXPECT_EQ(conditioned[paper.size()].name, "motion.joint_length");
  EXPECT_EQ(conditioned[paper.size() + 3].name, "held-" + vocabulary.names()[0] + "." + paper[4 * m * m].name);
  EXPECT_EQ(conditioned.back().name, "held-" + vocabulary.names().back() + ".motion.duration");
  EXPECT_EQ(conditioned.back().group, "held-" + vocabulary.names().back());

  // Two made-up trajectories with hand-set motion summaries and paper rows 0, 1, 2, ...
  std::vector<Trajectory> trajectories(2);
  trajectories[0].joint_length = 1.5, trajectories[0].object_length = 0.7, trajectories[0].duration = 4.0;
  trajectories[1].joint_length = 2.5, trajectories[1].object_length = 0.9, trajectories[1].duration = 6.0;
  Eigen::MatrixXd rows(2, static_cast<Eigen::Index>(paper.size()));
  for (Eigen::Index c = 0; c < rows.cols(); ++c) rows(0, c) = static_cast<double>(c), rows(1, c) = -static_cast<double>(c);
  EXPECT_EQ(extend_features(rows, scene, trajectories, FeatureSet::kPaper), rows);
  const Eigen::MatrixXd out = extend_features(rows, scene, trajectories, FeatureSet::kTaskConditioned);
  ASSERT_EQ(out.cols(), static_cast<Eigen::Index>(conditioned.size()));
  EXPECT_EQ(out.leftCols(rows.cols()), rows);
  const auto p = static_cast<Eigen::Index>(paper.size());
  EXPECT_EQ(out(1, p), 2.5);
  EXPECT_EQ(out(1, p + 1), 0.9);
  EXPECT_EQ(out(1, p + 2), 6.0);
  const auto liquid = *vocabulary.index_of("liquid");
  ASSERT_TRUE(scene.manipulated.attributes & (AttributeMask{1} << liquid));
  for (std::size_t a = 0; a < m; ++a) {
    const bool held = scene.manipulated.attributes & (AttributeMask{1} << a);
    const Eigen::Index begin = p + 3 + static_cast<Eigen::Index>(a) * 78;
    for (Eigen::Index k = 0; k < 75; ++k)
      EXPECT_EQ(out(0, begin + k), held ? rows(0, static_cast<Eigen::Index>(4 * m * m) + k) : 0.0) << a << " " << k;
    EXPECT_EQ(out(0, begin + 75), held ? 1.5 : 0.0) << a;
    EXPECT_EQ(out(0, begin + 77), held ? 4.0 : 0.0) << a;
  }
  // A model's names tell its set.
  std::vector<std::string> names;
  for (const auto& f : conditioned) names.push_back(f.name);
  EXPECT_EQ(feature_set_of(names, vocabulary), FeatureSet::kTaskConditioned);
  names.resize(paper.size());
  EXPECT_EQ(feature_set_of(names, vocabulary), FeatureSet::kPaper);
  names.pop_back();
  EXPECT_EQ(feature_set_of(names, vocabulary), std::nullopt);
  EXPECT_EQ(parse_feature_set("task-conditioned"), FeatureSet::kTaskConditioned);
  COACTIVE_EXPECT_INPUT_ERROR(parse_feature_set("rich"), "--features: unknown feature set 'rich'");
}

}  // namespace
}  // namespace coactive
