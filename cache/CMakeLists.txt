# trc_cache: records, octree, weights, gradients, radius policy, placement,
# splatting, the hemisphere gather. Pure math apart from state (octree, store)
# and policy (placement).
add_library(trc_cache STATIC
  hemisphere.cpp
  hemisphere_gather.cpp
  path_reuse.cpp
  hsh.cpp
  cache_file.cpp
  reprojection.cpp
  hsh_projection.cpp
  phong_hsh.cpp
  octree.cpp
  secondary_cache.cpp
  splat.cpp
  gl_splat.cpp
)
target_link_libraries(trc_cache PUBLIC trc_renderer PRIVATE trc_gpu OpenGL::OpenGL)
