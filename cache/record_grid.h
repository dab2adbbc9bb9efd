// A uniform grid over a box that lists, per cell, the ids of the spheres
// overlapping it: a point look-up reads one cell, whatever the tree depth.
// For records whose reach is clamped from below (the secondary cache's),
// where a loose octree's point query walks several children per level.
// Spheres are clipped to the box; a query outside it finds nothing. A
// sphere that would be listed in more than kMaxCells cells goes to one list
// that every query reads instead (memory stays linear in the records,
// whatever the settings). A query reads that list, then its cell's, each in
// insertion order: a fixed order, whatever the threads.
#pragma once

#include <Imath/ImathBox.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

class RecordGrid {
 public:
  RecordGrid() = default;
  // Cells of side about `cell` (at most max_cells per axis) over `bounds`.
  RecordGrid(const Imath::Box3f& bounds, float cell, int max_cells = 64) : lo_(bounds.min) {
    V3f size = bounds.isEmpty() ? V3f(1) : bounds.size();
    float side = std::max({size.x, size.y, size.z, 1e-6f});
    cell = std::max(cell, side / float(max_cells));
    inv_ = 1.f / cell;
    for (int k = 0; k < 3; ++k) n_[k] = std::clamp(int(std::ceil(size[k] * inv_)), 1, max_cells);
    cells_.resize(size_t(n_[0]) * size_t(n_[1]) * size_t(n_[2]));
  }

  static constexpr size_t kMaxCells = 4096;

  void insert(uint32_t id, const V3f& c, float radius) {
    int a[3], b[3];
    size_t span = 1;
    for (int k = 0; k < 3; ++k) {
      a[k] = clamp_cell(k, (c[k] - radius - lo_[k]) * inv_);
      b[k] = clamp_cell(k, (c[k] + radius - lo_[k]) * inv_);
      span *= size_t(b[k] - a[k] + 1);
    }
    ++count_;
    if (span > kMaxCells) {
      everywhere_.push_back(id);
      return;
    }
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) cells_[index(x, y, z)].push_back(id);
  }

  // fn(id) for the ids listed for p: a superset of the spheres containing p.
  template <class F>
  void query(const V3f& p, F&& fn) const {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      float f = (p[k] - lo_[k]) * inv_;
      if (!(f >= 0.f) || f >= float(n_[k])) return;
      c[k] = int(f);
    }
    for (uint32_t id : everywhere_) fn(id);
    for (uint32_t id : cells_[index(c[0], c[1], c[2])]) fn(id);
  }
  size_t size() const { return count_; }

 private:
  int clamp_cell(int k, float f) const {
    if (!(f > 0.f)) return 0;  // NaN too
    return std::min(n_[k] - 1, int(f));
  }
  size_t index(int x, int y, int z) const {
    return (size_t(z) * size_t(n_[1]) + size_t(y)) * size_t(n_[0]) + size_t(x);
  }
  V3f lo_{0};
  float inv_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<uint32_t>> cells_{1};
  std::vector<uint32_t> everywhere_;  // spheres over more than kMaxCells cells
  size_t count_ = 0;
};

}  // namespace trc
