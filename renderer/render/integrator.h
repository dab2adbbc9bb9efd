// The integrator interface: pbrt-v4's layering with Mitsuba's pre/post hooks,
// made frame-aware. Time enters only through the FrameContext.
//   begin_sequence(frames)  -> e.g. a record pass over the whole job range
//   prepare_frame(frame)    -> e.g. age records, G-buffer, splat, fill holes
//   render_frame(frame)     -> the pixels
//   end_frame(frame)        -> stats, coverage
// The registry of integrators lives in integrators/registry.h.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/film/film.h"
#include "renderer/render/camera.h"
#include "renderer/render/job.h"
#include "renderer/render/lights.h"

namespace trc {

struct FrameContext {
  int frame = 0;
  float time = 0;
  const Scene* scene = nullptr;
  const Accel* accel = nullptr;  // updated to this frame
  const Job* job = nullptr;
  SceneState state;
  Camera camera;
  FrameLights lights;
};

struct FrameStats {
  uint64_t rays = 0;
  uint64_t dropped_samples = 0;  // non-finite sample values discarded (and reported)
  std::vector<std::pair<std::string, double>> numbers;  // written to the log and EXR metadata
  void add(const std::string& name, double v) { numbers.emplace_back(name, v); }
};

// Fraction of the frame done, for progress bars; callable from worker threads.
using ProgressFn = std::function<void(double)>;

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // `frames` are the frames this run shades; `frame_at(f)` gives the state of
  // any frame of the job (the accel is updated to it).
  virtual void begin_sequence(const std::vector<int>& /*frames*/,
                              const std::function<FrameContext(int)>& /*frame_at*/) {}
  virtual void prepare_frame(const FrameContext& /*ctx*/) {}
  virtual void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                            const ProgressFn& progress) = 0;
  virtual void end_frame(const FrameContext& /*ctx*/, FrameStats& /*stats*/) {}
  // Samples per pixel, for metadata.
  virtual int spp() const { return 0; }
  // Bytes a frame needs beyond the film (G-buffers, per-pixel tables), for
  // the memory estimate checked before a job starts; records are not counted.
  virtual uint64_t working_bytes(const Job& /*job*/) const { return 0; }
  // The bytes /limits/memory_gb leaves after that estimate, for what grows
  // while the job runs (trc's kept gather hits); `origin`: the settings file.
  virtual void set_memory_budget(uint64_t /*bytes*/, const std::string& /*origin*/) {}
};

}  // namespace trc
