# One GoogleTest binary; ctest sees each test through gtest_discover_tests.
include(GoogleTest)
add_executable(trc_tests
  test_animation.cpp
  test_transform.cpp
  test_sampling.cpp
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
  test_hsh.cpp
  test_radiance_cache.cpp
  test_temporal.cpp
  test_temporal_cache.cpp
  test_temporal_passes.cpp
  test_compare.cpp
)
target_link_libraries(trc_tests PRIVATE trc_integrators trc_renderer GTest::gtest_main)
target_compile_definitions(trc_tests PRIVATE
  TRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRC_BINARY="$<TARGET_FILE:trc>")
add_dependencies(trc_tests trc)
gtest_discover_tests(trc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
