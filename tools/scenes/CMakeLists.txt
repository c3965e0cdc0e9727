# The scene library (issue 17, item 5): the examples, the zoo, the synthetic bench
# mechanisms and the test scenes, designed in one model (design.hpp) and written by one
# Thyme writer; mechfab-scenes writes examples/ and examples/zoo/ from it, and the test
# Examples.AreWhatTheGeneratorsMake checks that the bundled files are what it makes.
set(MECHFAB_SCENES_SOURCES
  design.cpp         # numerics, geometry, gears, the Design model
  checks.cpp         # .phn writer, read-back, sidecar, static checks
  kinematics.cpp     # kinematic sweep and the dynamic Checker
  examples.cpp       # the example scenes (generate_examples)
  zoo.cpp            # the zoo list, README and generate_zoo
  zoo_common.cpp
  zoo_sliders.cpp
  zoo_linkages.cpp
  zoo_gears.cpp
  zoo_cams.cpp
  synthetic.cpp      # the synthetic bench mechanisms (scripts/bench)
  to_scene.cpp       # a Design as the core's Scene (the core's reader on write_phn)
  test_scenes.cpp)   # the end-to-end tests' scenes as Thyme text

add_library(mechfab_scenes STATIC ${MECHFAB_SCENES_SOURCES})
# Included as "scenes/<name>.hpp".
target_include_directories(mechfab_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# mechfab_core for to_scene (the core's reader) and hand_scenes.hpp (the core's types).
target_link_libraries(mechfab_scenes PUBLIC mechfab_core fmt::fmt nlohmann_json::nlohmann_json)
# Default output directories and tests/golden/zoo.json are found in the source tree.
target_compile_definitions(mechfab_scenes PRIVATE
  MECHFAB_SCENES_REPO_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/../..")
# The floats the bundled files were made with (first by Python generators, which this
# library replaced byte for byte): libm is
# called at run time (no constant folding, no pow(x, 2) -> x * x, no sin + cos -> sincos),
# and no fused multiply-add.
target_compile_options(mechfab_scenes PRIVATE -ffp-contract=off
  -fno-builtin-sin -fno-builtin-cos -fno-builtin-tan -fno-builtin-asin -fno-builtin-acos
  -fno-builtin-atan -fno-builtin-atan2 -fno-builtin-pow -fno-builtin-exp -fno-builtin-log
  -fno-builtin-fmod -fno-builtin-hypot)
mechfab_warnings(mechfab_scenes)

add_executable(mechfab-scenes main.cpp)
target_link_libraries(mechfab-scenes PRIVATE mechfab_scenes CLI11::CLI11)
target_compile_definitions(mechfab-scenes PRIVATE
  MECHFAB_SCENES_REPO_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/../..")
mechfab_warnings(mechfab-scenes)
# build/mechfab-scenes, next to build/mechfab, also under add_subdirectory()
set_target_properties(mechfab-scenes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
