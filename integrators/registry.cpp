#include "integrators/registry.h"

#include "integrators/irradiance_cache.h"
#include "integrators/path.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/error.h"

namespace trc {

const std::vector<IntegratorEntry>& integrator_entries() {
  static const std::vector<IntegratorEntry> entries = {
      {"path", "reference path tracer (NEE + MIS, Russian roulette)", add_path_settings,
       [](const Settings& s) { return std::make_unique<PathIntegrator>(path_params(s)); }},
      {"ic", "irradiance caching, per frame (Ward; octree or splat gather)", add_ic_settings,
       [](const Settings& s) { return std::make_unique<IrradianceCacheIntegrator>(ic_params(s)); }},
      {"rc", "irradiance caching + radiance caching of glossy lobes (HSH records), per frame",
       add_rc_settings,
       [](const Settings& s) {
         return std::make_unique<IrradianceCacheIntegrator>(ic_params(s, true));
       }},
      {"trc",
       "temporal radiance caching: records live across frames (E(t+1) by reprojection); glossy "
       "lobes "
       "from temporal radiance records with /trc/radiance",
       add_trc_settings,
       [](const Settings& s) {
         return std::make_unique<TemporalCacheIntegrator>(ic_params(s, s.get_bool("/trc/radiance")),
                                                          trc_params(s, Job::from(s)));
       }},
  };
  return entries;
}

const SettingsRegistry& all_settings() {
  static const SettingsRegistry reg = [] {
    SettingsRegistry r;
    std::vector<std::string> names;
    for (const auto& e : integrator_entries()) names.push_back(e.name);
    add_render_settings(r, names);
    for (const auto& e : integrator_entries()) e.add_settings(r);
    return r;
  }();
  return reg;
}

std::unique_ptr<Integrator> create_integrator(const Settings& settings) {
  std::string name = settings.get_string("/integrator");
  for (const auto& e : integrator_entries())
    if (e.name == name) return e.create(settings);
  throw InputError(settings.file(), "/integrator", "unknown integrator '" + name + "'");
}

}  // namespace trc
