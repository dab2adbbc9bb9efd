# One GoogleTest binary; ctest sees each test through gtest_discover_tests.
include(GoogleTest)
add_executable(trc_tests
  test_animation.cpp
  test_transform.cpp
  test_sampling.cpp
  test_sampler.cpp
  test_light_tree.cpp
  test_emitter_pairs.cpp
  test_light_sampling.cpp
  test_pixel_shading.cpp
  test_gltf_loader.cpp
  test_loader_errors.cpp
  test_settings.cpp
  test_accel.cpp
  test_render.cpp
  test_output.cpp
  test_scenes.cpp
  test_cache_math.cpp
  test_octree.cpp
  test_cache_gradients.cpp
  test_ic.cpp
  test_secondary_cache.cpp
  test_hsh.cpp
  test_radiance_cache.cpp
  test_temporal.cpp
  test_temporal_cache.cpp
  test_sphere_bvh.cpp
  test_path_reuse.cpp
  test_riding_records.cpp
  test_lifespans.cpp
  test_temporal_passes.cpp
  test_temporal_radiance.cpp
  test_compare.cpp
  test_equal_time.cpp
  test_farm.cpp
  test_hardening.cpp
  test_fuzz_corpus.cpp
  test_environment.cpp
  test_embedded_images.cpp
  test_deform.cpp
  test_materials.cpp
  test_tangents.cpp
  test_gl_splat.cpp
  test_allocator.cpp
)
target_link_libraries(trc_tests PRIVATE trc_fuzz_targets trc_integrators trc_farm trc_gpu trc_renderer GTest::gtest_main OpenGL::OpenGL OpenGL::EGL)
target_compile_definitions(trc_tests PRIVATE
  TRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRC_BINARY="$<TARGET_FILE:trc>")
add_dependencies(trc_tests trc)
gtest_discover_tests(trc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The farm on a real single-node Slurm cluster, started by the script itself
# (installing slurm-wlm and munge when missing). Exit 77 = skipped, with the
# reason: only where Slurm cannot run; under CI=true it must run.
add_test(NAME farm.slurm_cluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/test_farm.sh $<TARGET_FILE:trc> ${PROJECT_SOURCE_DIR})
set_tests_properties(farm.slurm_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# trc bench end to end on a tiny size, and its HTML report checked in headless
# Chromium (installed by the script when missing; exit 77 = skipped, never
# under CI=true).
add_test(NAME bench.report_in_chromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh $<TARGET_FILE:trc> ${PROJECT_SOURCE_DIR})
set_tests_properties(bench.report_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
