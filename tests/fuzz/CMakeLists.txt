# The fuzz targets' bodies (a library the tests replay the regression corpus
# through) and, with TRC_FUZZ (clang), the libFuzzer binaries tools/fuzz.sh runs.
add_library(trc_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(trc_fuzz_targets PUBLIC trc_integrators trc_cache trc_renderer)
target_include_directories(trc_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

if(TRC_FUZZ)
  foreach(t gltf settings cache_file)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE trc_fuzz_targets)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
