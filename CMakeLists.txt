cmake_minimum_required(VERSION 3.25)
project(mechfab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MECHFAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MECHFAB_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MECHFAB_FUZZ "Build libFuzzer targets (clang only) instead of the CLI and tests" OFF)
option(MECHFAB_SANITIZE "Build everything with ASan and UBSan" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # libstdc++ 12 offers <expected> only when __cpp_concepts >= 202002L; Debian's clang 14-16
  # claims 201907L although it compiles what <expected> uses (checked by the fuzz build).
  add_compile_options(-U__cpp_concepts -D__cpp_concepts=202002L -Wno-builtin-macro-redefined)
endif()

include(cmake/warnings.cmake)
include(cmake/dependencies.cmake)
include(cmake/report_js.cmake)

if(MECHFAB_SANITIZE OR MECHFAB_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MECHFAB_FUZZ)
  # Coverage instrumentation for the library too, or libFuzzer mutates blind.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Each third-party library's adapter is an object library of its own, and only it is
# compiled with that library's headers and flags (docs/ARCHITECTURE.md, "Boundaries"); the
# core links the adapters' objects and, link-only, the libraries they need.
set(MECHFAB_ADAPTERS "")
function(mechfab_adapter name source)
  add_library(${name} OBJECT ${source})
  target_include_directories(${name} PRIVATE include)
  target_link_libraries(${name} PRIVATE fmt::fmt ${ARGN})
  mechfab_warnings(${name})
  add_dependencies(${name} mechfab_include_boundaries)
  set(MECHFAB_ADAPTERS ${MECHFAB_ADAPTERS} ${name} PARENT_SCOPE)
  foreach(dep IN LISTS ARGN)
    list(APPEND MECHFAB_ADAPTER_LIBS "$<LINK_ONLY:${dep}>")
  endforeach()
  set(MECHFAB_ADAPTER_LIBS ${MECHFAB_ADAPTER_LIBS} PARENT_SCOPE)
endfunction()
set(MECHFAB_ADAPTER_LIBS "")
mechfab_adapter(mechfab_clipper src/polygon/clipper_adapter.cpp PkgConfig::POLYCLIPPING)
mechfab_adapter(mechfab_box2d src/sim/box2d_adapter.cpp box2d::box2d)
mechfab_adapter(mechfab_z3 src/layout/z3_solver.cpp PkgConfig::Z3)
mechfab_adapter(mechfab_cbc src/layout/cbc_solver.cpp PkgConfig::CBC)
mechfab_adapter(mechfab_libzip src/scene/phz_archive.cpp PkgConfig::LIBZIP)
mechfab_adapter(mechfab_lib3mf src/io/threemf_adapter.cpp PkgConfig::LIB3MF)
mechfab_adapter(mechfab_cgal src/geometry/cgal_adapter.cpp CGAL::CGAL)
mechfab_adapter(mechfab_eigen_cholmod src/chassis/cholmod_adapter.cpp mechfab_cholmod)
mechfab_adapter(mechfab_zlib src/io/png_io.cpp ZLIB::ZLIB)
mechfab_adapter(mechfab_httplib src/serve/http_server.cpp PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

add_library(mechfab_core STATIC
  src/polygon/outline_checks.cpp
  src/polygon/convex_decomposition.cpp
  src/polygon/region.cpp
  src/analysis/observe.cpp
  src/layout/orient_graph.cpp
  src/layout/depth_model.cpp
  src/layout/repair.cpp
  src/scene/thyme_parser.cpp
  src/scene/algodoo_scene.cpp
  src/scene/scene.cpp
  src/scene/validate_scene.cpp
  src/scene/read_scene.cpp
  src/scene/write_thyme.cpp
  src/scene/scene_json.cpp
  src/io/summary_json.cpp
  src/sim/trajectory_json.cpp
  src/analysis/observations_io.cpp
  src/layout/layout_io.cpp
  src/geometry/geometry_io.cpp
  src/io/atomic_file.cpp
  src/io/stl_io.cpp
  src/pipeline/build.cpp
  src/pipeline/print_estimate.cpp
  src/geometry/part_solids.cpp
  src/geometry/stack_mesher.cpp
  src/kit/print_flat.cpp
  src/kit/kit_plan.cpp
  src/kit/kit_body.cpp
  src/kit/kit_pack.cpp
  src/chassis/topopt.cpp
  src/report/report_html.cpp src/report/preview.cpp ${MECHFAB_REPORT_JS_CPP}
  src/chassis/chassis.cpp
  src/chassis/chassis_io.cpp
  src/verify/verify.cpp
)
target_include_directories(mechfab_core PUBLIC include)
# The boundaries (docs/ARCHITECTURE.md, "Boundaries"): every build first checks that each
# third-party header is included by its adapter only; a breach stops the build.
file(GLOB_RECURSE MECHFAB_BOUNDED_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp ${PROJECT_SOURCE_DIR}/include/*.hpp
  ${PROJECT_SOURCE_DIR}/app/*.cpp)
add_custom_command(OUTPUT include_boundaries.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake
  COMMAND ${CMAKE_COMMAND} -E touch include_boundaries.stamp
  DEPENDS ${MECHFAB_BOUNDED_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake
  COMMENT "Checking that each third-party header is included by its adapter only"
  VERBATIM)
add_custom_target(mechfab_include_boundaries DEPENDS include_boundaries.stamp)
add_dependencies(mechfab_core mechfab_include_boundaries)
foreach(adapter IN LISTS MECHFAB_ADAPTERS)
  target_sources(mechfab_core PRIVATE $<TARGET_OBJECTS:${adapter}>)
endforeach()
target_link_libraries(mechfab_core PUBLIC fmt::fmt PRIVATE nlohmann_json::nlohmann_json ${MECHFAB_ADAPTER_LIBS})
mechfab_warnings(mechfab_core)

if(MECHFAB_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()

add_executable(mechfab app/main.cpp)
target_link_libraries(mechfab PRIVATE mechfab_core CLI11::CLI11)
mechfab_warnings(mechfab)
# The CLI contract: the binary lives at build/mechfab whatever the generator.
set_target_properties(mechfab PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

# The scene library and build/mechfab-scenes, which writes examples/ and examples/zoo/.
add_subdirectory(tools/scenes)

if(MECHFAB_BUILD_TESTS OR MECHFAB_BUILD_BENCH)
  add_subdirectory(support)
endif()
if(MECHFAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MECHFAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
