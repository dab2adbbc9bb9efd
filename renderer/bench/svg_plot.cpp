#include "renderer/bench/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "renderer/core/html.h"

namespace trc {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

std::string svg_plot(const std::string& id, const std::string& title, const std::string& xlabel,
                     const std::string& ylabel, const std::vector<PlotSeries>& in_series, int width,
                     int height, bool log_axes) {
  // Log axes: plot log10 of the values, label ticks with the values.
  std::vector<PlotSeries> series = in_series;
  if (log_axes)
    for (PlotSeries& s : series)
      for (auto& [x, y] : s.points) {
        x = x > 0 ? std::log10(x) : NAN;
        y = y > 0 ? std::log10(y) : NAN;
      }
  auto label = [&](double v) { return fmt(log_axes ? std::pow(10.0, v) : v); };
  double x0 = INFINITY, x1 = -INFINITY, y0 = log_axes ? INFINITY : 0,
         y1 = -INFINITY;  // linear y from 0: errors
  for (const PlotSeries& s : series)
    for (auto [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x);
      y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (!(x1 >= x0)) x0 = 0, x1 = 1;
  if (!(y1 >= y0)) y0 = 0, y1 = 1;
  if (!(y1 > y0)) y1 = y0 + 1;
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  double pad = (x1 - x0) * 0.05;
  x0 -= pad, x1 += pad;
  y1 += (y1 - y0) * 0.05;
  if (log_axes) y0 -= (y1 - y0) * 0.05;
  const double L = 70, R = 150, T = 30, B = 45;  // margins; the legend sits on the right
  double pw = width - L - R, ph = height - T - B;
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return T + ph - (y - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg data-plot=\"" << html_escape(id) << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\""
    << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect x=\"0\" y=\"0\" width=\"" << width << "\" height=\"" << height
    << "\" fill=\"white\"/>\n"
    << "<text x=\"" << L << "\" y=\"18\" font-size=\"13\">" << html_escape(title) << "</text>\n"
    << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#888\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    double xv = x0 + (x1 - x0) * k / 4, yv = y0 + (y1 - y0) * k / 4;
    o << "<text x=\"" << X(xv) << "\" y=\"" << T + ph + 14 << "\" text-anchor=\"middle\">"
      << label(xv) << "</text>\n"
      << "<text x=\"" << L - 4 << "\" y=\"" << Y(yv) + 4 << "\" text-anchor=\"end\">" << label(yv)
      << "</text>\n"
      << "<line x1=\"" << L << "\" x2=\"" << L + pw << "\" y1=\"" << Y(yv) << "\" y2=\"" << Y(yv)
      << "\" stroke=\"#eee\"/>\n";
  }
  o << "<text x=\"" << L + pw / 2 << "\" y=\"" << height - 8 << "\" text-anchor=\"middle\">"
    << html_escape(xlabel) << "</text>\n<text transform=\"translate(14," << T + ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">" << html_escape(ylabel) << "</text>\n";
  int row = 0;
  for (const PlotSeries& s : series) {
    std::string pts;
    for (auto [x, y] : s.points)
      if (std::isfinite(x) && std::isfinite(y)) pts += fmt(X(x)) + "," + fmt(Y(y)) + " ";
    if (s.line && !pts.empty())
      o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"1.5\" points=\""
        << pts << "\"/>\n";
    for (auto [x, y] : s.points)
      if (std::isfinite(x) && std::isfinite(y))
        o << "<circle cx=\"" << X(x) << "\" cy=\"" << Y(y) << "\" r=\"3\" fill=\"" << s.color
          << "\"/>\n";
    double ly = T + 10 + 16 * row++;
    o << "<rect x=\"" << L + pw + 10 << "\" y=\"" << ly - 8
      << "\" width=\"10\" height=\"10\" fill=\"" << s.color << "\"/><text x=\"" << L + pw + 24
      << "\" y=\"" << ly + 1 << "\">" << html_escape(s.name) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace trc
