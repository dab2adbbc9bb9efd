# trc_integrators: the path tracer (reference) and, later, the caches; the registry.
add_library(trc_integrators STATIC
  path.cpp
  irradiance_cache.cpp
  cache_shading.cpp
  reprojected_hits.cpp
  temporal_cache.cpp
  temporal_radiance.cpp
  registry.cpp
)
target_link_libraries(trc_integrators PUBLIC trc_renderer trc_cache)
