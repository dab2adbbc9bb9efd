#include "renderer/film/film.h"

#include <cmath>

namespace trc {
namespace {
bool finite(const Color& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}
}  // namespace

std::string Film::find_non_finite() const {
  auto where = [&](const char* layer, size_t i) {
    return std::string(layer) + " (" + std::to_string(i % size_t(width)) + ", " +
           std::to_string(i / size_t(width)) + ")";
  };
  for (size_t i = 0; i < pixel_count(); ++i) {
    if (!finite(beauty[i])) return where("beauty", i);
    if (!finite(direct[i])) return where("direct", i);
    if (!finite(indirect[i])) return where("indirect", i);
    if (!finite(albedo[i])) return where("albedo", i);
    if (!is_finite(normal[i])) return where("normal", i);
    if (!std::isfinite(depth[i])) return where("depth", i);
  }
  for (const auto& [name, px] : extra)
    for (size_t i = 0; i < px.size(); ++i)
      if (!finite(px[i])) return where(name.c_str(), i);
  return "";
}

}  // namespace trc
