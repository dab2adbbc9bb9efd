# Benchmarks and helper programs around the renderer.
add_executable(trc_bench_path bench_path.cpp)
target_link_libraries(trc_bench_path PRIVATE trc_integrators trc_renderer embree TBB::tbb)
add_executable(trc_bench_ic bench_ic.cpp)
target_link_libraries(trc_bench_ic PRIVATE trc_integrators trc_renderer)
add_executable(trc_bench_rc bench_rc.cpp)
target_link_libraries(trc_bench_rc PRIVATE trc_integrators trc_renderer)
add_executable(trc_bench_trc bench_trc.cpp)
target_link_libraries(trc_bench_trc PRIVATE trc_bench trc_integrators trc_renderer)
# The splat pass alone: CPU splat, octree gather, GPU splat (prints a table).
add_executable(trc_bench_splat bench_splat.cpp)
target_link_libraries(trc_bench_splat PRIVATE trc_cache trc_gpu trc_renderer)
