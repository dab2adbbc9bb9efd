// The frame loop: for each frame, the scene's state at that time, the Embree
// update, the integrator's hooks, the EXR (+ PNG) written atomically.
#pragma once

#include <memory>

#include "renderer/core/progress.h"
#include "renderer/film/image_io.h"
#include "renderer/render/emitter_pairs.h"
#include "renderer/render/integrator.h"
#include "renderer/render/settings.h"

namespace trc {

// Picks the camera a job names (index or name); InputError naming /camera otherwise.
const CameraDesc& select_camera(const Scene& scene, const Job& job);

class Session {
 public:
  Session(const Scene& scene, const Job& job, const Settings& settings);
  ~Session();

  // State of the scene, camera and lights at `frame`, with the accel updated to it.
  FrameContext frame(int frame);
  // Renders one frame (prepare + render + end) into a film.
  Film render(Integrator& integrator, const FrameContext& ctx, FrameStats& stats,
              const ProgressFn& progress = {});
  // The whole job: every frame in the range, skipping existing ones under resume.
  // Returns the number of frames rendered.
  int run(Integrator& integrator, bool plain_progress = false);
  // Bytes the job needs per frame (film, EXR buffer, the integrator's working set).
  uint64_t memory_estimate(const Integrator& integrator) const;
  // Before any work: the memory estimate against /limits/memory_gb, and every
  // frame's outputs writable and replaceable. InputError naming the setting.
  // The integrator is given what the limit leaves (set_memory_budget).
  void check_job(Integrator& integrator, const std::vector<int>& todo) const;
  // The estimate against /limits/memory_gb alone (InputError above it); the
  // integrator is given what the limit leaves. For a pass that writes no frames.
  void check_memory(Integrator& integrator) const;

  // A frame's EXR and PNG preview: both encoded and written before either is
  // published; RenderError (and nothing written) on a non-finite pixel or a failed write.
  void write(const FrameContext& ctx, const Film& film, const FrameStats& stats, double seconds,
             const Integrator& integrator);

  Accel& accel() { return *accel_; }

 private:
  ImageMetadata metadata(const FrameContext& ctx, const FrameStats& stats, double seconds,
                         const Integrator& integrator) const;
  // write()'s files, from the film and its metadata alone (safe on another thread).
  void publish(int frame, const Film& film, const ImageMetadata& meta) const;
  // Whether run() writes a frame while the next renders: not under one
  // thread, which promises one core.
  bool overlap_writes() const { return job_.threads != 1; }

  const Scene& scene_;
  const Job& job_;
  const Settings& settings_;
  std::unique_ptr<Accel> accel_;
  const CameraDesc* camera_;
  std::shared_ptr<const Environment> environment_;
  PairCache pairs_;  // the facing pick's pairs, made once for the session's frames
};

}  // namespace trc
