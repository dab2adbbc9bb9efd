// Display transform for previews through OpenColorIO (the only OCIO user).
// The config is $OCIO when set, else trc's built-in config (film/trc.ocio).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace trc {

class DisplayTransform {
 public:
  // Scene-linear to `display`/`view` (empty: the config's defaults).
  explicit DisplayTransform(const std::string& display = "", const std::string& view = "");
  ~DisplayTransform();
  // In place, interleaved RGB floats.
  void apply(std::vector<float>& rgb, int width, int height) const;
  const std::string& description() const { return description_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string description_;
};

// The built-in config's text.
const char* builtin_ocio_config();

}  // namespace trc
