// `trc compare`: a result sequence against a reference sequence (or two
// frames): per frame and overall RMSE, relative RMSE, relMSE and flicker, on
// the beauty and, when both have it, the indirect AOV; the beauty's RMSE on
// the reference's silhouette and seam pixels (`edges`, from its depth and
// normal AOVs, metrics::edge_mask); a difference heat map
// and a side-by-side image (result | reference | difference) per frame; a
// JSON summary. Every input problem is an InputError naming the file and the
// frame, raised before anything is written.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace trc {

struct CompareJob {
  std::string result, reference;  // paths, or patterns with a run of '#'
  int first = 0, last = 0;        // frames, for patterns
  std::string out;                // folder for the images and summary.json ("" = none)
};

// Runs the comparison; returns the summary (also written to out/summary.json).
nlohmann::json compare_sequences(const CompareJob& job);

}  // namespace trc
