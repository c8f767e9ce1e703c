#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace coactive {

/// Candidate indices ordered by decreasing score. Equal scores are ordered by a seeded
/// pseudo-random key of the candidate index (SplitMix64 of seed and index), so ties are broken
/// the same way for the same seed and never by input order alone. NaN scores rank last.
std::vector<std::size_t> rank_by_score(const Eigen::VectorXd& scores, std::uint64_t tie_seed);

/// nDCG@k as in the paper: DCG@k = sum over ranks i = 1..k of l_(i) / log2(i + 1), with l_(i)
/// the label (gain) of the candidate at rank i, divided by the DCG@k of the ideal order
/// (labels sorted decreasingly). k larger than the candidate count uses all candidates.
/// Returns 0 when every label is 0 (the ideal DCG is 0).
/// @pre order is a permutation of 0 .. labels.size()-1, k >= 1
double ndcg_at_k(const std::vector<std::size_t>& order, const std::vector<double>& labels, std::size_t k);

/// The chance level: the expected nDCG@k of a uniformly random ranking, exactly. Every rank
/// i <= min(k, n) holds each candidate with probability 1 / n, so E[DCG@k] = mean(labels) x
/// sum over i of 1 / log2(i + 1), divided by the ideal DCG@k. 0 when every label is 0.
/// @pre k >= 1
double expected_random_ndcg(const std::vector<double>& labels, std::size_t k);

}  // namespace coactive
