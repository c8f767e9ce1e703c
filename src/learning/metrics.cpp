#include "coactive/learning/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "coactive/core/random.h"

namespace coactive {

std::vector<std::size_t> rank_by_score(const Eigen::VectorXd& scores, std::uint64_t tie_seed) {
  std::vector<std::size_t> order(static_cast<std::size_t>(scores.size()));
  std::iota(order.begin(), order.end(), std::size_t{0});
  // NaN scores rank last (among themselves by the tie rule), which keeps the order a strict
  // weak ordering whatever the scores.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double sa = scores[static_cast<Eigen::Index>(a)], sb = scores[static_cast<Eigen::Index>(b)];
    const bool na = std::isnan(sa), nb = std::isnan(sb);
    if (na != nb) return nb;
    if (!na && sa != sb) return sa > sb;
    const std::uint64_t ka = derive_seed(tie_seed, a), kb = derive_seed(tie_seed, b);
    return ka != kb ? ka < kb : a < b;
  });
  return order;
}

double ndcg_at_k(const std::vector<std::size_t>& order, const std::vector<double>& labels, std::size_t k) {
  const std::size_t n = std::min(k, order.size());
  auto dcg = [&](const std::vector<double>& gains) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += gains[i] / std::log2(static_cast<double>(i) + 2.0);
    return sum;
  };
  std::vector<double> ranked(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) ranked[i] = labels[order[i]];
  std::vector<double> ideal = labels;
  std::sort(ideal.begin(), ideal.end(), std::greater<>());
  const double best = dcg(ideal);
  return best > 0.0 ? dcg(ranked) / best : 0.0;
}

double expected_random_ndcg(const std::vector<double>& labels, std::size_t k) {
  if (labels.empty()) return 0.0;
  const std::size_t n = std::min(k, labels.size());
  std::vector<double> ideal = labels;
  std::sort(ideal.begin(), ideal.end(), std::greater<>());
  const double mean = std::accumulate(labels.begin(), labels.end(), 0.0) / static_cast<double>(labels.size());
  double best = 0.0, expected = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double discount = 1.0 / std::log2(static_cast<double>(i) + 2.0);
    best += ideal[i] * discount;
    expected += mean * discount;
  }
  return best > 0.0 ? expected / best : 0.0;
}

}  // namespace coactive
