# trc_cache: records, octree, weights, gradients, temporal policy (issues 3-5).
# Nothing here yet: the foundation has no cache; the target exists so the
# integrators can link it from the start.
add_library(trc_cache INTERFACE)
target_link_libraries(trc_cache INTERFACE trc_renderer)
