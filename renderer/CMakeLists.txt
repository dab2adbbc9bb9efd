# trc_renderer: everything a frame needs that is not an integrator or the cache.

# The built-in OCIO config is embedded so a relocated binary still has it.
set(TRC_OCIO_SRC ${CMAKE_CURRENT_SOURCE_DIR}/film/trc.ocio)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TRC_OCIO_SRC})
file(READ ${TRC_OCIO_SRC} TRC_OCIO_TEXT)
file(WRITE ${CMAKE_BINARY_DIR}/generated/renderer/film/trc_ocio_config.h
  "// Generated from renderer/film/trc.ocio by CMake.\n#pragma once\nstatic const char kTrcOcioConfig[] = R\"trcocio(${TRC_OCIO_TEXT})trcocio\";\n")

add_library(trc_renderer STATIC
  core/allocator.cpp
  core/files.cpp
  core/log.cpp
  core/parallel.cpp
  core/progress.cpp
  core/spherical_triangle.cpp
  scene/animation.cpp
  scene/scene.cpp
  scene/deform.cpp
  scene/tangents.cpp
  scene/gltf_accessor.cpp
  scene/gltf_loader.cpp
  scene/gltf_precheck.cpp
  scene/json_syntax.cpp
  accel/accel.cpp
  film/film.cpp
  film/image_io.cpp
  film/texture.cpp
  film/color.cpp
  film/compare.cpp
  film/video.cpp
  render/settings.cpp
  render/job.cpp
  render/camera.cpp
  render/surface.cpp
  render/environment.cpp
  render/lights.cpp
  render/light_bvh.cpp
  render/emitter_pairs.cpp
  render/direct.cpp
  render/frame_change.cpp
  render/session.cpp
)
# pick() and pmf() of the light tree and of the facing pick, and direct
# light's two sides' choice of solid angle or area, must compute the same
# floats: no FMA contraction that could differ between two inlined copies.
set_source_files_properties(render/light_bvh.cpp render/lights.cpp render/direct.cpp
                                                 core/spherical_triangle.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(trc_renderer PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(trc_renderer
  PUBLIC Imath::Imath nlohmann_json::nlohmann_json
  PRIVATE embree OpenImageIO::OpenImageIO PkgConfig::OCIO TBB::tbb TinyGLTF::TinyGLTF)

# The OpenGL wrapper: a headless EGL context, shaders, buffers (the GPU splat's).
# GL 4.5 entry points from libglvnd's libOpenGL; the driver (Mesa's llvmpipe,
# or NVIDIA's) is found by EGL at run time.
add_library(trc_gpu STATIC gpu/gl_context.cpp gpu/gl.cpp)
target_link_libraries(trc_gpu PUBLIC trc_renderer PRIVATE OpenGL::OpenGL OpenGL::EGL)

# The farm: job plans and scripts (pure) and the Slurm wrapper.
add_library(trc_farm STATIC farm/farm_job.cpp farm/slurm.cpp)
target_link_libraries(trc_farm PUBLIC trc_renderer)

# The bench: jobs against references, the paper's tables, the HTML report.
# It runs the integrators, so it sits above them.
add_library(trc_bench STATIC bench/bench.cpp bench/estimate_error.cpp bench/report.cpp bench/svg_plot.cpp)
target_link_libraries(trc_bench PUBLIC trc_integrators trc_renderer)

add_executable(trc cli/main.cpp cli/cli.cpp cli/args.cpp cli/farm_cli.cpp cli/bench_cli.cpp)
target_link_libraries(trc PRIVATE trc_bench trc_integrators trc_farm trc_gpu trc_renderer)
