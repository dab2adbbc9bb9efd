#include "renderer/film/compare.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "renderer/core/error.h"
#include "renderer/film/color.h"
#include "renderer/film/image_io.h"
#include "renderer/film/metrics.h"

namespace trc {

namespace fs = std::filesystem;

namespace {

struct Images {
  int width = 0, height = 0;
  std::vector<Color> beauty, indirect;  // indirect empty when absent
  std::vector<uint8_t> edges;  // silhouette pixels, from depth and normal (empty when absent)
};

Images load(const std::string& path, int frame) {
  ImageData img = read_image(path);
  std::string where = "frame " + std::to_string(frame);
  Images f;
  f.width = img.width;
  f.height = img.height;
  int r = img.channel("R"), g = img.channel("G"), b = img.channel("B");
  if (r < 0 || g < 0 || b < 0) throw InputError(path, where, "has no R, G, B channels");
  int ir = img.channel("indirect.R"), ig = img.channel("indirect.G"),
      ib = img.channel("indirect.B");
  size_t n = size_t(img.width) * size_t(img.height);
  f.beauty.resize(n);
  if (ir >= 0 && ig >= 0 && ib >= 0) f.indirect.resize(n);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      size_t i = size_t(y) * size_t(img.width) + size_t(x);
      f.beauty[i] = Color(img.at(x, y, r), img.at(x, y, g), img.at(x, y, b));
      if (!f.indirect.empty())
        f.indirect[i] = Color(img.at(x, y, ir), img.at(x, y, ig), img.at(x, y, ib));
      const Color& c = f.beauty[i];
      const Color d = f.indirect.empty() ? Color(0) : f.indirect[i];
      if (!std::isfinite(c.x + c.y + c.z + d.x + d.y + d.z))
        throw InputError(
            path, where,
            "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is not finite");
    }
  int dz = img.channel("depth.Z"), nx = img.channel("normal.X"), ny = img.channel("normal.Y"),
      nz = img.channel("normal.Z");
  if (dz >= 0 && nx >= 0 && ny >= 0 && nz >= 0) {
    std::vector<float> depth(n);
    std::vector<V3f> normal(n);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        size_t i = size_t(y) * size_t(img.width) + size_t(x);
        depth[i] = img.at(x, y, dz);
        normal[i] = V3f(img.at(x, y, nx), img.at(x, y, ny), img.at(x, y, nz));
        if (!std::isfinite(depth[i])) depth[i] = 0;
      }
    f.edges = metrics::edge_mask(depth, normal, img.width, img.height);
  }
  return f;
}

nlohmann::json metrics_of(const std::vector<Color>& x, const std::vector<Color>& r) {
  double rmse = metrics::rmse(x, r), mean = metrics::mean(r);
  return {{"rmse", rmse},
          {"relative_rmse", mean > 0 ? rmse / mean : 0.0},
          {"relmse", metrics::rel_mse(x, r)},
          {"reference_mean", mean}};
}

// A heat map of |x - r| (luminance), black to red to yellow to white at `scale`.
std::vector<float> heat(const std::vector<Color>& x, const std::vector<Color>& r, double scale) {
  std::vector<float> rgb(x.size() * 3);
  for (size_t i = 0; i < x.size(); ++i) {
    float t = scale > 0 ? float(std::abs(luminance(x[i]) - luminance(r[i])) / scale) : 0.f;
    t = std::clamp(t, 0.f, 1.f) * 3.f;
    rgb[3 * i] = std::min(1.f, t);
    rgb[3 * i + 1] = std::clamp(t - 1.f, 0.f, 1.f);
    rgb[3 * i + 2] = std::clamp(t - 2.f, 0.f, 1.f);
  }
  return rgb;
}

}  // namespace

nlohmann::json compare_sequences(const CompareJob& job) {
  bool seq =
      job.result.find('#') != std::string::npos || job.reference.find('#') != std::string::npos;
  int first = seq ? job.first : 0, last = seq ? job.last : 0;
  if (last < first) throw InputError("command line", "--frames", "empty frame range");
  // Every file first: a missing frame on either side is named before anything is read or written.
  std::vector<std::string> missing;
  for (int f = first; f <= last; ++f)
    for (const std::string& p : {pattern_path(job.result, f), pattern_path(job.reference, f)})
      if (!fs::is_regular_file(p)) missing.push_back(p);
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 10) list += ", ... (" + std::to_string(missing.size()) + " in all)";
    throw InputError(missing.front(), "", "missing frames: " + list);
  }
  std::vector<Images> xs, rs;
  for (int f = first; f <= last; ++f) {
    std::string pr = pattern_path(job.result, f), pf = pattern_path(job.reference, f);
    Images x = load(pr, f), r = load(pf, f);
    if (x.width != r.width || x.height != r.height)
      throw InputError(pr, "frame " + std::to_string(f),
                       "resolution " + std::to_string(x.width) + "x" + std::to_string(x.height) +
                           " differs from the reference's " + std::to_string(r.width) + "x" +
                           std::to_string(r.height) + " (" + pf + ")");
    if (!xs.empty() && (x.width != xs[0].width || x.height != xs[0].height))
      throw InputError(pr, "frame " + std::to_string(f),
                       "resolution differs from the sequence's first frame");
    xs.push_back(std::move(x));
    rs.push_back(std::move(r));
  }
  bool indirect = true;
  for (size_t i = 0; i < xs.size(); ++i)
    indirect = indirect && !xs[i].indirect.empty() && !rs[i].indirect.empty();

  nlohmann::json summary;
  summary["result"] = job.result;
  summary["reference"] = job.reference;
  summary["frames"] = {first, last};
  nlohmann::json per = nlohmann::json::array();
  std::vector<std::vector<Color>> xb, rb, xi, ri;
  double overall_rmse = 0, overall_indirect = 0, overall_edges = 0, edge_fraction = 0;
  bool edges = true;
  for (const Images& r : rs) edges = edges && !r.edges.empty();
  for (size_t i = 0; i < xs.size(); ++i) {
    nlohmann::json m;
    m["frame"] = first + int(i);
    m["beauty"] = metrics_of(xs[i].beauty, rs[i].beauty);
    overall_rmse += m["beauty"]["rmse"].get<double>() / double(xs.size());
    if (edges) {  // the beauty on the reference's silhouette and seam pixels
      double count = 0;
      for (uint8_t e : rs[i].edges) count += e;
      double er = metrics::masked_rmse(xs[i].beauty, rs[i].beauty, rs[i].edges);
      m["edges"] = {{"rmse", er}, {"fraction", count / double(rs[i].edges.size())}};
      overall_edges += er / double(xs.size());
      edge_fraction += count / double(rs[i].edges.size()) / double(xs.size());
    }
    if (indirect) {
      m["indirect"] = metrics_of(xs[i].indirect, rs[i].indirect);
      overall_indirect += m["indirect"]["rmse"].get<double>() / double(xs.size());
    }
    if (i > 0) {  // flicker of this frame pair alone: error over time
      m["beauty"]["flicker"] =
          metrics::flicker({xs[i - 1].beauty, xs[i].beauty}, {rs[i - 1].beauty, rs[i].beauty});
      if (indirect)
        m["indirect"]["flicker"] = metrics::flicker({xs[i - 1].indirect, xs[i].indirect},
                                                    {rs[i - 1].indirect, rs[i].indirect});
    }
    per.push_back(m);
    xb.push_back(xs[i].beauty);
    rb.push_back(rs[i].beauty);
    if (indirect) xi.push_back(xs[i].indirect), ri.push_back(rs[i].indirect);
  }
  summary["per_frame"] = per;
  summary["overall"]["beauty"] = {{"rmse", overall_rmse}, {"flicker", metrics::flicker(xb, rb)}};
  if (edges) summary["overall"]["edges"] = {{"rmse", overall_edges}, {"fraction", edge_fraction}};
  if (indirect)
    summary["overall"]["indirect"] = {{"rmse", overall_indirect},
                                      {"flicker", metrics::flicker(xi, ri)}};

  if (!job.out.empty()) {
    fs::create_directories(job.out);
    static const DisplayTransform display;
    for (size_t i = 0; i < xs.size(); ++i) {
      int f = first + int(i), w = xs[i].width, h = xs[i].height;
      double scale = 4 * std::max(1e-6, per[i]["beauty"]["rmse"].get<double>());
      std::vector<float> hm = heat(xs[i].beauty, rs[i].beauty, scale);
      char name[64];
      std::snprintf(name, sizeof name, "/diff.%04d.png", f);
      write_png(job.out + name, hm, w, h);
      // result | reference | difference, the first two through the display transform.
      std::vector<float> side(size_t(3 * w) * size_t(h) * 3);
      std::vector<float> a(size_t(w) * size_t(h) * 3), b(a.size());
      for (size_t p = 0; p < xs[i].beauty.size(); ++p)
        for (int c = 0; c < 3; ++c)
          a[3 * p + size_t(c)] = xs[i].beauty[p][c], b[3 * p + size_t(c)] = rs[i].beauty[p][c];
      display.apply(a, w, h);
      display.apply(b, w, h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int c = 0; c < 3; ++c) {
            size_t src = (size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c);
            size_t row = size_t(y) * size_t(3 * w);
            side[(row + size_t(x)) * 3 + size_t(c)] = a[src];
            side[(row + size_t(w + x)) * 3 + size_t(c)] = b[src];
            side[(row + size_t(2 * w + x)) * 3 + size_t(c)] = hm[src];
          }
      std::snprintf(name, sizeof name, "/side.%04d.png", f);
      write_png(job.out + name, side, 3 * w, h);
    }
    write_text_file(job.out + "/summary.json", summary.dump(2) + "\n");
  }
  return summary;
}

}  // namespace trc
