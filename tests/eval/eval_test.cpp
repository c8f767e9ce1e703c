#include "coactive/eval/evaluation.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "synthetic_suite.h"
#include "test_support.h"

namespace coactive {
namespace {

TEST(Feedback, EachModelOnAHandMadeRanking) {
  const std::vector<std::size_t> order = {0, 1, 2, 3, 4, 5};
  const std::vector<double> scores = {2, 1, 3, 5, 4, 1};
  Rng rng(1);
  // Scanning from the top, candidate 2 (score 3) is the first better than the top (score 2).
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneToReplaceTop, order, scores, rng), 2u);
  // The best of the top five is candidate 3 (score 5).
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneFromFive, order, scores, rng), 3u);
  // Five random candidates of six: the best drawn is 3 unless 3 was left out, then 4.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng r(seed);
    const auto choice = user_feedback(FeedbackModel::kApproximateArgmax, order, scores, r);
    ASSERT_TRUE(choice.has_value());
    EXPECT_TRUE(*choice == 3u || *choice == 4u) << *choice;
    Rng again(seed);
    EXPECT_EQ(user_feedback(FeedbackModel::kApproximateArgmax, order, scores, again), choice);
  }
  // When the top is already the best, no model gives feedback.
  const std::vector<std::size_t> best_first = {3, 0, 1, 2, 4, 5};
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneToReplaceTop, best_first, scores, rng));
  EXPECT_FALSE(user_feedback(FeedbackModel::kClickOneFromFive, best_first, scores, rng));
  EXPECT_FALSE(user_feedback(FeedbackModel::kApproximateArgmax, best_first, scores, rng));
  // Ties go to the higher-ranked candidate.
  EXPECT_EQ(user_feedback(FeedbackModel::kClickOneFromFive, order, {1, 4, 4, 2, 2, 2}, rng), 1u);
  COACTIVE_EXPECT_INPUT_ERROR(parse_feedback_model("shout"), "--feedback: unknown feedback model 'shout'");
}

class SyntheticSuite : public ::testing::Test {
 protected:
  void SetUp() override { testing::write_synthetic_suite(dir); }
  testing::TempDir dir;
};

TEST_F(SyntheticSuite, RunsEndToEndDeterministically) {
  Dataset dataset = read_dataset(dir.path());
  ASSERT_EQ(dataset.tasks.size(), 2u);
  featurize_dataset(dataset);
  EvalOptions options;
  options.iterations = 12;
  const EvalResult a = run_evaluation(dataset, options);
  const EvalResult b = run_evaluation(dataset, options);
  ASSERT_EQ(a.ndcg1.size(), 12u);
  ASSERT_EQ(a.ndcg3.size(), 12u);
  ASSERT_EQ(a.regret.size(), 12u);
  EXPECT_EQ(a.ndcg3, b.ndcg3);
  EXPECT_EQ(a.regret, b.regret);
  for (double v : a.ndcg3) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_EQ(a.by_category.size(), 2u);
  EXPECT_GT(a.feedbacks, 0u);
  options.setting = "pretrained";
  const EvalResult pre = run_evaluation(dataset, options);
  EXPECT_EQ(pre.ndcg3.size(), 12u);
  options.learner = "geometric";
  const EvalResult geometric = run_evaluation(dataset, options);
  // The Geometric ranking never learns: its nDCG is the same at every iteration.
  EXPECT_EQ(geometric.ndcg3.front(), geometric.ndcg3.back());
}

TEST_F(SyntheticSuite, BadInputNamesTheFileAndEntry) {
  const auto labels = dir.path() / "t0s0" / "labels.json";
  auto doc = nlohmann::json::parse(testing::read_text(labels));
  const std::string first = doc["labels"].begin().key();
  doc["labels"][first] = 7;
  dir.write("t0s0/labels.json", doc.dump());
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "labels\\.json: labels\\." + first + ": a label is a whole number from 1 to 5");
  doc["labels"].erase(first);
  dir.write("t0s0/labels.json", doc.dump());
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "labels\\.json: labels\\." + first + ": the trajectory has no label");
  doc["labels"][first] = 3;
  dir.write("t0s0/labels.json", doc.dump());
  std::filesystem::remove(dir.path() / "t1s1" / "trajectories.json");
  COACTIVE_EXPECT_INPUT_ERROR(read_dataset(dir.path()), "suite\\.json: tasks\\[1\\]\\.scenarios\\[1\\]\\.trajectories: the file .* does not exist");
}

}  // namespace
}  // namespace coactive
