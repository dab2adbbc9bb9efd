// A small SVG chart (lines and points on linear or log-log axes) for the bench report:
// pure text out, no state.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace trc {

struct PlotSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
  bool line = true;  // joined, or points only
  std::string color = "#1f77b4";
};

// An <svg data-plot="id"> element, width x height pixels, with axes, ticks,
// labels and a legend. Non-finite points are skipped; with `log_axes` both
// axes are logarithmic (a slope there is a convergence rate) and points <= 0
// are skipped too.
std::string svg_plot(const std::string& id, const std::string& title, const std::string& xlabel,
                     const std::string& ylabel, const std::vector<PlotSeries>& series,
                     int width = 560, int height = 320, bool log_axes = false);

}  // namespace trc
