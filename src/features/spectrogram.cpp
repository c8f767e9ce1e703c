#include "coactive/features/spectrogram.h"

#include <cmath>
#include <complex>
#include <numbers>

#include <unsupported/Eigen/FFT>

namespace coactive {

Eigen::MatrixXd spectrogram(const std::vector<double>& signal, int window, int hop) {
  std::vector<double> padded = signal;
  if (static_cast<int>(padded.size()) < window) padded.resize(static_cast<std::size_t>(window), padded.empty() ? 0.0 : padded.back());
  const int length = static_cast<int>(padded.size());
  const int regular = 1 + (length - window) / hop;
  const bool tail = (length - window) % hop != 0;  // one more window, ending at the last sample
  const int frames = regular + (tail ? 1 : 0);
  const int bins = window / 2 + 1;
  std::vector<double> hann(static_cast<std::size_t>(window));
  double energy = 0.0;
  for (int i = 0; i < window; ++i) {
    hann[static_cast<std::size_t>(i)] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * i / window);
    energy += hann[static_cast<std::size_t>(i)] * hann[static_cast<std::size_t>(i)];
  }
  Eigen::FFT<double> fft;
  Eigen::MatrixXd out(frames, bins);
  std::vector<double> segment(static_cast<std::size_t>(window));
  std::vector<std::complex<double>> spectrum;
  for (int f = 0; f < frames; ++f) {
    const int begin = f < regular ? f * hop : length - window;
    double mean = 0.0;
    for (int i = 0; i < window; ++i) mean += padded[static_cast<std::size_t>(begin + i)];
    mean /= window;
    for (int i = 0; i < window; ++i)
      segment[static_cast<std::size_t>(i)] = (padded[static_cast<std::size_t>(begin + i)] - mean) * hann[static_cast<std::size_t>(i)];
    fft.fwd(spectrum, segment);
    for (int k = 0; k < bins; ++k) out(f, k) = std::norm(spectrum[static_cast<std::size_t>(k)]) / energy;
  }
  return out;
}

Eigen::Vector2d band_power(const Eigen::MatrixXd& spectrogram, Eigen::Index row_begin, Eigen::Index row_end) {
  const Eigen::Index bins = spectrogram.cols();  // window/2 + 1
  const Eigen::Index window = 2 * (bins - 1);
  const Eigen::Index split = std::max<Eigen::Index>(1, window / 4);
  Eigen::Vector2d power = Eigen::Vector2d::Zero();
  const Eigen::Index rows = row_end - row_begin;
  if (rows <= 0) return power;
  power[0] = spectrogram.block(row_begin, 1, rows, split).mean();
  if (bins - 1 - split > 0) power[1] = spectrogram.block(row_begin, 1 + split, rows, bins - 1 - split).mean();
  return power;
}

}  // namespace coactive
