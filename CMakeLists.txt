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

add_library(mechfab_core STATIC
  src/polygon/clipper_adapter.cpp
  src/polygon/outline_checks.cpp
  src/polygon/convex_decomposition.cpp
  src/polygon/region.cpp
  src/sim/box2d_adapter.cpp
  src/analysis/observe.cpp
  src/layout/orient_graph.cpp
  src/layout/depth_model.cpp
  src/layout/z3_solver.cpp
  src/layout/cbc_solver.cpp
  src/scene/thyme_parser.cpp
  src/scene/algodoo_scene.cpp
  src/scene/scene.cpp
  src/scene/validate_scene.cpp
  src/scene/phz_archive.cpp
  src/scene/read_scene.cpp
  src/scene/write_thyme.cpp
  src/io/scene_json.cpp
  src/io/summary_json.cpp
  src/io/trajectory_json.cpp
  src/io/observations_io.cpp
  src/io/layout_io.cpp
  src/io/geometry_io.cpp
  src/io/atomic_file.cpp
  src/io/stl_io.cpp src/io/threemf_adapter.cpp
  src/pipeline/build.cpp
  src/geometry/part_solids.cpp
  src/geometry/stack_mesher.cpp
  src/geometry/cgal_adapter.cpp
  src/chassis/topopt.cpp
  src/chassis/cholmod_adapter.cpp
  src/report/report_html.cpp ${MECHFAB_REPORT_JS_CPP}
  src/chassis/chassis.cpp
  src/io/chassis_io.cpp
  src/io/png_io.cpp
  src/verify/verify.cpp
)
target_include_directories(mechfab_core PUBLIC include)
target_link_libraries(mechfab_core PUBLIC fmt::fmt PRIVATE nlohmann_json::nlohmann_json PkgConfig::LIBZIP PkgConfig::POLYCLIPPING PkgConfig::Z3 PkgConfig::CBC PkgConfig::LIB3MF box2d::box2d CGAL::CGAL mechfab_cholmod ZLIB::ZLIB)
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

if(MECHFAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MECHFAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
