# What the tests and the benchmarks share, in one small library (neither includes from the
# other's folder): the test helpers (test_support.hpp), the cached simulated and built
# examples (sim_support.hpp, built_support.hpp) and the synthetic mechanisms, as
# observations (synthetic.hpp) and as whole scenes (synthetic_scene.hpp). Included as
# "mechfab_support/<name>.hpp". The project's paths are compile definitions, never the
# working directory.
add_library(mechfab_support STATIC mechfab_support/synthetic_scene.cpp)
target_include_directories(mechfab_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mechfab_support PUBLIC mechfab_core)
target_compile_definitions(mechfab_support PUBLIC
  MECHFAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MECHFAB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
mechfab_warnings(mechfab_support)
