#pragma once

#include <vector>

#include <Eigen/Core>

namespace coactive {

/// Short-time power spectrum of a uniformly sampled signal: Hann windows of `window` samples
/// every `hop` samples, plus a last window ending at the last sample when the hops do not reach
/// it (a signal shorter than a window is padded with its last value), the mean of each window
/// removed, one-sided power |X_k|^2 / sum(w^2) for bins k = 0 .. window/2. Rows are
/// frames in time order, columns frequency bins (bin k is k/window of the sampling rate).
/// @pre window >= 2, hop >= 1
Eigen::MatrixXd spectrogram(const std::vector<double>& signal, int window, int hop);

/// Mean power of the bins 1 .. window/4 (low band) and window/4+1 .. window/2 (high band)
/// over the rows [row_begin, row_end) of a spectrogram.
Eigen::Vector2d band_power(const Eigen::MatrixXd& spectrogram, Eigen::Index row_begin, Eigen::Index row_end);

}  // namespace coactive
