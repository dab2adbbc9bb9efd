#include "renderer/bench/report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/bench/svg_plot.h"
#include "renderer/core/error.h"
#include "renderer/core/html.h"
#include "renderer/film/image_io.h"

namespace trc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    unsigned v =
        (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {t[v >> 18], t[v >> 12 & 63], t[v >> 6 & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    unsigned v = (unsigned char)in[i] << 16;
    out += {t[v >> 18], t[v >> 12 & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {t[v >> 18], t[v >> 12 & 63], t[v >> 6 & 63], '='};
  }
  return out;
}

std::string data_uri(const std::string& path, const char* mime) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RenderError("report: cannot read " + path);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  return std::string("data:") + mime + ";base64," + base64(bytes);
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// A table cell holding summary[pointer] (times scale).
std::string cell(const json& summary, const std::string& pointer, double scale = 1,
                 const std::string& suffix = "") {
  const json& v = summary.at(json::json_pointer(pointer));
  if (!v.is_number())
    return "<td>" + html_escape(v.is_string() ? v.get<std::string>() : v.dump()) + "</td>";
  std::string attrs = " data-key=\"" + html_escape(pointer) + "\"";
  if (scale != 1) attrs += " data-scale=\"" + fmt(scale) + "\"";
  return "<td" + attrs + ">" + fmt(v.get<double>() * scale) + suffix + "</td>";
}

const char* kColors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd",
                         "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"};

}  // namespace

void write_report(const json& s, const std::string& out) {
  auto image = [&](const json& img, const std::string& key, const std::string& alt) -> std::string {
    if (!img.contains(key)) return "";
    return "<figure><img alt=\"" + html_escape(alt) + "\" src=\"" +
           data_uri(out + "/" + img[key].get<std::string>(), "image/png") + "\"><figcaption>" +
           html_escape(alt) + "</figcaption></figure>\n";
  };
  std::ostringstream h;
  const json& pr = s["preset"];
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>trc bench: "
    << html_escape(pr["name"].get<std::string>())
    << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:1200px}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px "
       "6px;text-align:right}"
    << "th{background:#f4f4f4}td:first-child{text-align:left}figure{display:inline-block;margin:0."
       "5em}"
    << "img{image-rendering:pixelated;min-width:192px}figcaption{font-size:small}.front{font-"
       "weight:bold}</style>"
    << "</head><body>\n<h1>trc bench, preset " << html_escape(pr["name"].get<std::string>())
    << "</h1>\n<p>" << pr["resolution"][0] << "x" << pr["resolution"][1] << ", " << pr["frames"]
    << " frames per scene, a = " << fmt(pr["a"]) << ", a_t = " << fmt(pr["a_t"])
    << (pr.contains("cache_spp") ? ", ic and trc at " + pr["cache_spp"].dump() + " spp" : "")
    << ", reference: path tracer at " << pr["reference_spp"]
    << " spp (kept on disk, made once). RMSE and flicker on the beauty against the reference "
    << "(design/evaluation.md). Times are wall seconds on this machine; the paper's are "
       "theirs.</p>\n";

  // Table 2.
  h << "<h2>Table 2: per-frame against temporal caching</h2>\n<table "
       "id=\"table2\"><tr><th>scene</th>"
    << "<th>triangles</th><th>frames</th><th>per-frame s</th><th>temporal s</th><th>speedup</th>"
    << "<th>records per-frame</th><th>records temporal</th><th>record MB per-frame</th><th>record "
       "MB temporal</th>"
    << "<th>RMSE per-frame</th><th>RMSE temporal</th><th>RMSE indirect per-frame</th>"
    << "<th>RMSE indirect temporal</th><th>flicker per-frame</th><th>flicker temporal</th>"
    << "<th>paper: polygons</th><th>paper: frames</th><th>paper: per-frame s</th><th>paper: "
       "temporal s</th>"
    << "<th>paper: speedup</th></tr>\n";
  for (const auto& [name, row] : s["table2"].items()) {
    std::string k = "/table2/" + name + "/";
    h << "<tr><td>" << html_escape(name) << "</td>";
    for (const char* f :
         {"triangles", "frames", "per_frame_s", "temporal_s", "speedup", "records_per_frame",
          "records_temporal", "record_mb_per_frame", "record_mb_temporal", "rmse_per_frame",
          "rmse_temporal", "rmse_indirect_per_frame", "rmse_indirect_temporal", "flicker_per_frame",
          "flicker_temporal"})
      h << cell(s, k + f);
    if (row["paper"].empty()) {
      h << "<td></td><td></td><td></td><td></td><td></td>";
    } else {
      for (const char* f : {"polygons", "frames", "per_frame_s", "temporal_s", "speedup"})
        h << cell(s, k + "paper/" + f);
    }
    h << "</tr>\n";
  }
  h << "</table>\n";

  // E(t+1).
  if (s.contains("estimate")) {
    const json& e = s["estimate"];
    h << "<h2>E(t+1) estimate error (Table 1, Fig. 7)</h2>\n<p>" << e["records"] << " records of "
      << html_escape(e["scene"].get<std::string>())
      << "; |error of luminance| relative to a fresh gather at t+1 (same samples and estimator), "
         "floored at 5 % of"
      << " the median. Reprojection: " << fmt(e["ms_per_estimate"]) << " ms an estimate against "
      << fmt(e["ms_per_record"])
      << " ms a record's gather (each on one thread).</p>\n<table "
         "id=\"estimate\"><tr><th>estimate</th><th>min</th>"
      << "<th>max</th><th>mean</th><th>median</th></tr>\n";
    for (const char* m : {"reprojection", "constant"}) {
      h << "<tr><td>" << m << "</td>";
      for (const char* f : {"min", "max", "mean", "median"})
        h << cell(s, std::string("/estimate/") + m + "/" + f, 100, " %");
      h << "</tr>\n";
    }
    h << "</table>\n";
    std::vector<PlotSeries> ser;
    int c = 0;
    for (const char* m : {"reprojection", "constant"}) {
      PlotSeries p;
      p.name = m;
      p.color = kColors[c++];
      for (const json& pt : e[std::string("curve_") + m])
        p.points.push_back({std::min(1.0, pt[0].get<double>()), pt[1]});
      ser.push_back(p);
    }
    h << svg_plot("estimate_curve", "Fraction of records with error below x",
                  "relative error (clamped at 1)", "fraction of records", ser);
  }

  // trc against the path tracer at equal time.
  if (s.contains("equal_time") && !s["equal_time"].empty()) {
    h << "<h2>Equal time: trc against the path tracer</h2>\n<p>The path tracer's RMSE and flicker "
         "at trc's "
         "seconds per frame, interpolated in log-log between its runs.</p>\n"
      << "<table id=\"equal_time\"><tr><th>scene</th><th>trc s per frame</th><th>trc "
         "RMSE</th><th>path "
         "RMSE</th><th>ratio</th><th>trc flicker</th><th>path flicker</th><th>ratio</th><th>ic "
         "edge RMSE</th>"
         "<th>path edge RMSE (same spp)</th></tr>\n";
    for (const auto& [name, e] : s["equal_time"].items()) {
      std::string k = "/equal_time/" + name + "/";
      h << "<tr><td>" << html_escape(name) << "</td>" << cell(s, k + "trc_seconds_per_frame")
        << cell(s, k + "trc_rmse") << cell(s, k + "path_rmse") << cell(s, k + "rmse_ratio")
        << cell(s, k + "trc_flicker") << cell(s, k + "path_flicker") << cell(s, k + "flicker_ratio")
        << cell(s, k + "ic_rmse_edges") << cell(s, k + "path_rmse_edges_same_spp") << "</tr>\n";
    }
    h << "</table>\n";
  }

  // The references' own noise, from a second reference.
  if (s.contains("references")) {
    std::ostringstream rows;
    for (const auto& [name, r] : s["references"].items()) {
      if (!r.contains("noise_rmse")) continue;
      std::string k = "/references/" + name + "/";
      rows << "<tr><td>" << html_escape(name) << "</td>" << cell(s, k + "spp")
           << cell(s, k + "noise_rmse") << cell(s, k + "noise_rmse_indirect")
           << cell(s, k + "noise_flicker") << "</tr>\n";
    }
    if (!rows.str().empty())
      h << "<h2>The references' own noise</h2>\n<p>From a second reference with the next seed: "
           "the RMSE and flicker between the two over the square root of 2. Every error in "
           "these tables contains it.</p>\n"
        << "<table id=\"reference_noise\"><tr><th>scene</th><th>reference spp</th><th>its "
           "RMSE</th><th>its RMSE indirect</th><th>its flicker</th></tr>\n"
        << rows.str() << "</table>\n";
  }

  // Speed against error, per scene, on log-log axes.
  static const json kNone = json::object();
  const json& speed = s.contains("speed_error") ? s["speed_error"] : kNone;
  for (const auto& [name, se] : speed.items()) {
    if (!se.is_object() || !se.contains("points")) continue;  // an older summary's layout
    h << "<h2>Speed against error (" << html_escape(name) << ")</h2>\n"
      << "<table id=\"speed_error_" << html_escape(name)
      << "\"><tr><th>run</th><th>s per frame</th><th>RMSE</th><th>RMSE edges</th><th>RMSE "
         "indirect</th>"
      << "<th>flicker</th><th>Pareto (RMSE)</th><th>Pareto (edges)</th><th>Pareto "
         "(flicker)</th><th>RMSE / path's at equal time</th><th>flicker / path's</th></tr>\n";
    for (size_t i = 0; i < se["points"].size(); ++i) {
      const json& p = se["points"][i];
      std::string k = "/speed_error/" + name + "/points/" + std::to_string(i) + "/";
      h << "<tr><td>" << html_escape(p["label"].get<std::string>()) << "</td>"
        << cell(s, k + "seconds_per_frame") << cell(s, k + "rmse") << cell(s, k + "rmse_edges")
        << cell(s, k + "rmse_indirect") << cell(s, k + "flicker") << "<td>"
        << (p["pareto_rmse"].get<bool>() ? "yes" : "") << "</td><td>"
        << (p["pareto_rmse_edges"].get<bool>() ? "yes" : "") << "</td><td>"
        << (p["pareto_flicker"].get<bool>() ? "yes" : "") << "</td>"
        << (p.contains("rmse_ratio") ? cell(s, k + "rmse_ratio") : "<td></td>")
        << (p.contains("flicker_ratio") ? cell(s, k + "flicker_ratio") : "<td></td>") << "</tr>\n";
    }
    h << "</table>\n";
    for (const char* m : {"rmse", "rmse_edges", "flicker"}) {
      std::vector<PlotSeries> ser;
      int c = 0;
      for (const char* kind : {"path", "ic", "trc"}) {
        PlotSeries p;
        p.name = kind;
        p.line = false;
        p.color = kColors[c++];
        for (const json& pt : se["points"])
          if (pt["kind"] == kind) p.points.push_back({pt["seconds_per_frame"], pt[m]});
        ser.push_back(p);
      }
      PlotSeries front;
      front.name = "Pareto front";
      front.color = "#999999";
      std::vector<std::pair<double, double>> f;
      for (const json& pt : se["points"])
        if (pt[std::string("pareto_") + m].get<bool>())
          f.push_back({pt["seconds_per_frame"], pt[m]});
      std::sort(f.begin(), f.end());
      front.points = f;
      ser.insert(ser.begin(), front);  // drawn first: under the runs' points
      h << svg_plot(name + "_speed_" + m, name + ": time against " + m + " (log-log)",
                    "seconds per frame", m, ser, 560, 320, true);
    }
  }

  // Over time, and the images.
  for (const auto& [name, ot] : s["over_time"].items()) {
    h << "<h2>" << html_escape(name) << "</h2>\n";
    for (const char* m : {"rmse", "flicker"}) {
      std::vector<PlotSeries> ser;
      int c = 0;
      for (const auto& [label, vals] : ot[m].items()) {
        PlotSeries p;
        p.name = label;
        p.color = kColors[c++ % 8];
        for (size_t i = 0; i < vals.size(); ++i)
          if (vals[i].is_number()) p.points.push_back({ot["frames"][i], vals[i]});
        ser.push_back(p);
      }
      h << svg_plot(name + "_" + m, std::string(m) + " over time", "frame", m, ser, 460, 260);
    }
    const json& img = s["images"][name];
    h << "<div>"
      << image(img, "side_trc",
               name + ": trc | reference | difference, frame " + img["frame"].dump())
      << image(img, "side_ic", name + ": ic | reference | difference")
      << image(img, "diff_trc", name + ": trc heat map")
      << image(img, "lifespan", name + ": record lifespans (long green, short red)") << "</div>\n";
    if (img.contains("video"))
      h << "<video controls loop muted width=\"576\" src=\""
        << data_uri(out + "/" + img["video"].get<std::string>(), "video/mp4")
        << "\"></video><p>trc | reference | difference, every frame.</p>\n";
    else
      h << "<p>No video preview: ffmpeg was not found when the bench ran (Debian: apt-get install "
           "ffmpeg).</p>\n";
  }

  h << "<h2>Self-check</h2><pre id=\"trc-selfcheck\">not run (JavaScript off?)</pre>\n<script>\n"
    << "window.addEventListener('load', () => {\n"
    << "  const imgs = Array.from(document.images);\n"
    << "  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt);\n"
    << "  const plots = Array.from(document.querySelectorAll('svg[data-plot]'));\n"
    << "  const empty = plots.filter(p => { const b = p.getBBox(); return !(b.width > 0 && "
       "b.height > 0) ||\n"
    << "    p.querySelectorAll('circle,polyline').length === 0; }).map(p => p.dataset.plot);\n"
    << "  document.getElementById('trc-selfcheck').textContent = JSON.stringify({images: "
       "imgs.length, broken,\n"
    << "    plots: plots.length, empty_plots: empty, cells: "
       "document.querySelectorAll('td[data-key]').length});\n"
    << "});\n</script>\n</body></html>\n";
  write_text_file(out + "/report.html", h.str());
}

}  // namespace trc
