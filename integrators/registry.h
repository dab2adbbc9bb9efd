// The explicit list of integrators: name, settings, factory. The settings
// registry is built from it, so --help and validation see every integrator.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "renderer/render/integrator.h"
#include "renderer/render/settings.h"

namespace trc {

struct IntegratorEntry {
  std::string name;
  std::string doc;
  std::function<void(SettingsRegistry&)> add_settings;
  std::function<std::unique_ptr<Integrator>(const Settings&)> create;
};

const std::vector<IntegratorEntry>& integrator_entries();
// Every setting: the job's (renderer/render/job.cpp) and each integrator's.
const SettingsRegistry& all_settings();
std::unique_ptr<Integrator> create_integrator(const Settings& settings);

}  // namespace trc
