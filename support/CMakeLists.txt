# What the tests and the benchmarks share, in one small header-only library (neither includes
# from the other's folder): the test helpers (test_support.hpp) and the cached simulated and
# built examples (sim_support.hpp, built_support.hpp). Included as
# "mechfab_support/<name>.hpp". The scenes themselves (the synthetic bench mechanisms as
# scenes and as graphs, the test scenes, the hand-made stage fixtures) are the scene
# library's (tools/scenes, "scenes/<name>.hpp"), which this one passes on. The
# project's paths are compile definitions, never the working directory.
add_library(mechfab_support INTERFACE)
target_include_directories(mechfab_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mechfab_support INTERFACE mechfab_core mechfab_scenes)
target_compile_definitions(mechfab_support INTERFACE
  MECHFAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MECHFAB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
