// The bench's HTML report: one self-contained page (images and the video
// embedded as data URIs, plots as inline SVG) that opens from disk with no
// server. Every number in its tables carries data-key, the JSON pointer of
// the value in summary.json (data-scale when shown scaled, as percent), and
// the page checks on load that every image decoded and every plot drew,
// writing the result into <pre id="trc-selfcheck"> (the report test reads it
// through headless Chromium).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace trc {

// Writes <out>/report.html (temporary name, then renamed) from a bench summary.
void write_report(const nlohmann::json& summary, const std::string& out);

}  // namespace trc
