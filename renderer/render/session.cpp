#include "renderer/render/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/core/log.h"
#include "renderer/core/parallel.h"
#include "renderer/film/color.h"
#include "renderer/film/image_io.h"

namespace trc {
namespace {
std::string three_digits(float x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", double(x));
  return b;
}
}  // namespace

const CameraDesc& select_camera(const Scene& scene, const Job& job) {
  if (job.camera.is_number_integer()) {
    int i = job.camera.get<int>();
    if (i < 0 || size_t(i) >= scene.cameras.size())
      throw InputError(
          job.settings_file, "/camera",
          "camera " + std::to_string(i) + " out of range (" + scene.file + " has " +
              std::to_string(scene.cameras.size()) + " perspective camera node(s)" +
              (scene.orthographic_cameras ? "; its " + std::to_string(scene.orthographic_cameras) +
                                                " orthographic camera(s) are not rendered"
                                          : std::string()) +
              ")");
    return scene.cameras[size_t(i)];
  }
  std::string name = job.camera.get<std::string>();
  for (const CameraDesc& c : scene.cameras)
    if (c.name == name || scene.nodes[size_t(c.node)].name == name) return c;
  throw InputError(
      job.settings_file, "/camera",
      "no perspective camera named '" + name + "' in " + scene.file +
          (scene.orthographic_cameras ? " (orthographic cameras are not rendered)" : ""));
}

Session::Session(const Scene& scene, const Job& job, const Settings& settings)
    : scene_(scene),
      job_(job),
      settings_(settings),
      camera_(&select_camera(scene, job)),
      environment_(Environment::make(environment_params(settings), scene)) {
  // The image's aspect ratio frames the view (the vertical field of view is
  // the camera's): say so where the file's camera asked for another, with the
  // resolution that would match it.
  float aspect = float(job.width) / float(job.height), wanted = camera_->aspect_ratio;
  if (wanted > 0.f && std::abs(aspect / wanted - 1.f) > 0.01f)
    log::warn_once(
        "camera aspect " + camera_->name,
        scene.file + ": camera '" + camera_->name + "' has aspectRatio " + three_digits(wanted) +
            ", the image " + std::to_string(job.width) + "x" + std::to_string(job.height) +
            " has " + three_digits(aspect) +
            ": its vertical field of view is kept and the sides show more or less "
            "(/resolution [" +
            std::to_string(job.width) + ", " +
            std::to_string(std::clamp(std::lround(double(job.width) / wanted), 1l, 16384l)) +
            "] would match it)");
  scene.check_bounds(scene.at(0.f), "at rest");  // static geometry is built from this state
  accel_ = std::make_unique<Accel>(scene, job.emitter_scene);
}

Session::~Session() = default;

FrameContext Session::frame(int frame) {
  FrameContext ctx;
  ctx.frame = frame;
  ctx.time = job_.time_of(frame);
  ctx.scene = &scene_;
  ctx.accel = accel_.get();
  ctx.job = &job_;
  ctx.state = scene_.at(ctx.time);
  scene_.check_bounds(ctx.state, "at frame " + std::to_string(frame));
  accel_->update(ctx.state);
  ctx.camera = Camera(*camera_, ctx.state.world[size_t(camera_->node)], job_.width, job_.height);
  ctx.lights = FrameLights(scene_, ctx.state, *accel_, environment_, light_pick(job_.light_pick),
                           &pairs_, emitter_sampling(job_.light_sampling));
  return ctx;
}

Film Session::render(Integrator& integrator, const FrameContext& ctx, FrameStats& stats,
                     const ProgressFn& progress) {
  Film film(job_.width, job_.height);
  integrator.prepare_frame(ctx);
  integrator.render_frame(
      ctx, film, stats, progress ? progress : [](double) {});
  integrator.end_frame(ctx, stats);
  return film;
}

ImageMetadata Session::metadata(const FrameContext& ctx, const FrameStats& stats, double seconds,
                                const Integrator& integrator) const {
  ImageMetadata meta;
  meta.strings = {{"trc/scene", scene_.file},
                  {"trc/settings_file", job_.settings_file},
                  {"trc/integrator", integrator.name()},
                  {"trc/settings", settings_.to_json().dump()},
                  {"Software", "trc"}};
  meta.floats = {
      {"trc/frame", float(ctx.frame)},      {"trc/time", ctx.time},
      {"trc/spp", float(integrator.spp())}, {"trc/render_seconds", float(seconds)},
      {"trc/rays", float(stats.rays)},      {"trc/dropped_samples", float(stats.dropped_samples)}};
  for (const auto& [k, v] : stats.numbers) meta.floats.emplace_back("trc/" + k, float(v));
  meta.has_camera = true;
  meta.world_to_camera = ctx.camera.world_to_camera();
  meta.world_to_ndc = ctx.camera.world_to_ndc();
  return meta;
}

void Session::write(const FrameContext& ctx, const Film& film, const FrameStats& stats,
                    double seconds, const Integrator& integrator) {
  publish(ctx.frame, film, metadata(ctx, stats, seconds, integrator));
}

void Session::publish(int frame, const Film& film, const ImageMetadata& meta) const {
  // Both files are encoded and written under temporary names before either is
  // published (the EXR first: encode_exr refuses a non-finite pixel before
  // anything is on disk): a failed write (a full disk) leaves no preview of a frame
  // without its EXR, and never replaces a good file with a partial one.
  std::string exr = job_.frame_path(frame), png = job_.preview_path(frame);
  std::string exr_bytes = encode_exr(exr, film, meta, job_.half), png_tmp;
  if (job_.preview) {
    static const DisplayTransform display;
    std::vector<float> rgb(film.pixel_count() * 3);
    for (size_t i = 0; i < film.pixel_count(); ++i) {
      rgb[3 * i] = film.beauty[i].x;
      rgb[3 * i + 1] = film.beauty[i].y;
      rgb[3 * i + 2] = film.beauty[i].z;
    }
    display.apply(rgb, film.width, film.height);
    png_tmp = stage_file(png, encode_png(png, rgb, film.width, film.height));
  }
  std::string exr_tmp;
  try {
    exr_tmp = stage_file(exr, exr_bytes);
  } catch (...) {
    std::error_code ec;
    if (!png_tmp.empty()) std::filesystem::remove(png_tmp, ec);
    throw;
  }
  if (!png_tmp.empty()) publish_file(png_tmp, png);
  // The EXR last: its existence marks the frame done (--resume, trc farm).
  publish_file(exr_tmp, exr);
}

uint64_t Session::memory_estimate(const Integrator& integrator) const {
  // Film layers (beauty, direct, indirect, albedo, normal, depth: 64 B), up to
  // three debug AOVs, the interleaved EXR buffer (up to 28 floats), the PNG;
  // twice where a frame is written while the next renders.
  uint64_t pixels = uint64_t(job_.width) * uint64_t(job_.height);
  return pixels * (64 + 3 * 12 + 28 * 4 + 12) * (overlap_writes() ? 2 : 1) +
         integrator.working_bytes(job_) + (environment_ ? environment_->bytes() : 0);
}

void Session::check_job(Integrator& integrator, const std::vector<int>& todo) const {
  check_memory(integrator);
  // Every output can be written, before any frame (or record pass) is rendered.
  for (int f : todo) {
    check_output_path(job_.frame_path(f), kExrMagic, job_.settings_file, "/output/path");
    if (job_.preview)
      check_output_path(job_.preview_path(f), kPngMagic, job_.settings_file, "/output/preview");
  }
}

void Session::check_memory(Integrator& integrator) const {
  uint64_t need = memory_estimate(integrator), limit = job_.memory_limit_bytes();
  auto gib = [](uint64_t b) {
    std::ostringstream o;
    o.precision(3);
    o << double(b) / double(uint64_t(1) << 30) << " GiB";
    return o.str();
  };
  if (need > limit)
    throw InputError(job_.settings_file, "/resolution",
                     std::to_string(job_.width) + "x" + std::to_string(job_.height) + " at " +
                         std::to_string(integrator.spp()) + " spp needs about " + gib(need) +
                         ", more than " + gib(limit) + " (/limits/memory_gb)");
  log::info("memory estimate " + gib(need) + " of " + gib(limit) + " (/limits/memory_gb)");
  integrator.set_memory_budget(limit - need, job_.settings_file);
}

int Session::run(Integrator& integrator, bool plain_progress) {
  ThreadLimit limit(job_.threads);
  std::vector<int> frames;
  for (int f = job_.frame_start; f <= job_.frame_end; ++f) frames.push_back(f);
  std::vector<int> todo;
  for (int f : frames)
    if (!(job_.resume && std::filesystem::exists(job_.frame_path(f)))) todo.push_back(f);
  check_job(integrator, todo);
  integrator.begin_sequence(todo, [this](int f) { return frame(f); });
  Progress progress(int(frames.size()), plain_progress);
  int rendered = 0;
  // A frame's files are encoded and written on a thread of their own while
  // the next frame renders (zip compression is serial: at 80x60 it was a
  // twentieth of a 400-frame job's wall time). One at a time, in order; a
  // failed write is thrown once the next frame is rendered (that frame is
  // then not published). The done line, and the ETA, count a frame once it
  // is rendered. Should a render throw while a write is pending, the
  // future's destructor waits for that write, so its files are whole.
  std::future<void> pending;
  auto finish_pending = [&] {
    if (!pending.valid()) return;
    pending.get();
    ++rendered;
  };
  for (int f : frames) {
    std::string path = job_.frame_path(f);
    if (job_.resume && std::filesystem::exists(path)) {
      progress.frame_skipped(f, path + " exists (--resume)");
      continue;
    }
    auto start = std::chrono::steady_clock::now();
    FrameContext ctx = frame(f);
    FrameStats stats;
    Film film = render(integrator, ctx, stats, [&](double x) { progress.frame_progress(f, x); });
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (stats.dropped_samples)
      log::warn("frame " + std::to_string(f) + ": " + std::to_string(stats.dropped_samples) +
                " non-finite samples dropped");
    ImageMetadata meta = metadata(ctx, stats, seconds, integrator);
    std::ostringstream extra;
    for (const auto& [k, v] : stats.numbers) extra << ", " << k << " " << v;
    finish_pending();
    if (!overlap_writes()) {
      publish(f, film, meta);
      ++rendered;
    } else {
      pending = std::async(
          std::launch::async,
          [this, f, film = std::move(film), meta = std::move(meta)] { publish(f, film, meta); });
    }
    progress.frame_done(f, seconds, stats.rays, extra.str());
  }
  finish_pending();
  progress.finish();
  return rendered;
}

}  // namespace trc
