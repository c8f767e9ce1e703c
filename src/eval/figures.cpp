// SVG rendering of the experiments' figures: plain SVG 1.1 lines, circles, bars and text.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "coactive/eval/experiments.h"
#include "experiment_runs.h"

namespace coactive {

using namespace experiment_detail;

namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

namespace experiment_detail {
std::string number(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}
}  // namespace experiment_detail

namespace {

/// Tick values: about `count` round numbers covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int count) {
  const double span = std::max(hi - lo, 1e-12);
  const double raw = span / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  std::vector<double> out;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * span; v += step) out.push_back(std::abs(v) < 1e-12 ? 0.0 : v);
  return out;
}

}  // namespace

namespace experiment_detail {
std::string tick_label(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}
}  // namespace experiment_detail

std::string render_svg(const Figure& figure) {
  constexpr double kWidth = 720, kHeight = 440, kLeft = 70, kRight = 190, kTop = 40, kBottom = 60;
  const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  const bool bars = !figure.bar_groups.empty();
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  bool first = true;
  for (const Series& s : figure.series)
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const double x = bars ? static_cast<double>(i) : s.x[i];
      if (first) x_lo = x_hi = x, y_lo = y_hi = s.y[i], first = false;
      x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, s.y[i]), y_hi = std::max(y_hi, s.y[i]);
    }
  y_lo = std::min(y_lo, 0.0);
  if (y_hi <= y_lo) y_hi = y_lo + 1.0;
  y_hi += 0.05 * (y_hi - y_lo);
  if (bars) x_lo = -0.5, x_hi = static_cast<double>(figure.bar_groups.size()) - 0.5;
  if (x_hi <= x_lo) x_hi = x_lo + 1.0;
  auto px = [&](double x) { return kLeft + (x - x_lo) / (x_hi - x_lo) * plot_w; };
  auto py = [&](double y) { return kTop + (1.0 - (y - y_lo) / (y_hi - y_lo)) * plot_h; };

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight << "\" viewBox=\"0 0 "
      << kWidth << " " << kHeight << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << escape(figure.title)
      << "</text>\n";
  for (const double y : ticks(y_lo, y_hi, 6)) {
    svg << "<line x1=\"" << kLeft << "\" x2=\"" << kLeft + plot_w << "\" y1=\"" << py(y) << "\" y2=\"" << py(y)
        << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << kLeft - 6 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">"
        << tick_label(y) << "</text>\n";
  }
  if (bars) {
    for (std::size_t g = 0; g < figure.bar_groups.size(); ++g)
      svg << "<text x=\"" << px(static_cast<double>(g)) << "\" y=\"" << kTop + plot_h + 18 << "\" text-anchor=\"middle\">"
          << escape(figure.bar_groups[g]) << "</text>\n";
  } else {
    for (const double x : ticks(x_lo, x_hi, 8))
      svg << "<text x=\"" << px(x) << "\" y=\"" << kTop + plot_h + 18 << "\" text-anchor=\"middle\">" << tick_label(x)
          << "</text>\n";
  }
  svg << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << plot_w << "\" height=\"" << plot_h
      << "\" fill=\"none\" stroke=\"black\"/>\n"
      << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kHeight - 18 << "\" text-anchor=\"middle\">"
      << escape(figure.x_label) << "</text>\n"
      << "<text transform=\"translate(18," << kTop + plot_h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << escape(figure.y_label) << "</text>\n";
  const std::size_t n = figure.series.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Series& s = figure.series[k];
    const char* colour = kColours[k % 8];
    if (bars) {
      const double group_w = plot_w / static_cast<double>(figure.bar_groups.size()) * 0.8;
      const double bar_w = group_w / static_cast<double>(n);
      for (std::size_t g = 0; g < s.y.size() && g < figure.bar_groups.size(); ++g) {
        if (!std::isfinite(s.y[g])) continue;
        const double x = px(static_cast<double>(g)) - group_w / 2 + bar_w * static_cast<double>(k);
        svg << "<rect x=\"" << x << "\" y=\"" << py(s.y[g]) << "\" width=\"" << bar_w * 0.9 << "\" height=\""
            << py(y_lo) - py(s.y[g]) << "\" fill=\"" << colour << "\"><title>" << escape(s.name) << ": " << number(s.y[g])
            << "</title></rect>\n";
      }
    } else {
      svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\""
          << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
      for (std::size_t i = 0; i < s.y.size(); ++i)
        if (std::isfinite(s.y[i])) svg << px(s.x[i]) << "," << py(s.y[i]) << " ";
      svg << "\"/>\n";
      for (std::size_t i = 0; i < s.y.size(); ++i)
        if (std::isfinite(s.y[i]))
          svg << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"2.5\" fill=\"" << colour << "\"/>\n";
    }
    const double ly = kTop + 14 + 20 * static_cast<double>(k);
    svg << "<line x1=\"" << kLeft + plot_w + 12 << "\" x2=\"" << kLeft + plot_w + 36 << "\" y1=\"" << ly - 4 << "\" y2=\""
        << ly - 4 << "\" stroke=\"" << colour << "\" stroke-width=\"" << (bars ? 8 : 2) << "\""
        << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n<text x=\"" << kLeft + plot_w + 42 << "\" y=\"" << ly
        << "\">" << escape(s.name) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace coactive
