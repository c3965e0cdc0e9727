find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mechfab_tests
  unit/scene/thyme_parser_test.cpp
  unit/scene/algodoo_scene_test.cpp
  unit/scene/validate_scene_test.cpp
  unit/scene/real_scenes_test.cpp
  unit/io/scene_json_test.cpp
  unit/io/mesh_io_test.cpp
  unit/pipeline/cli_test.cpp
  unit/pipeline/docs_test.cpp
  unit/polygon/convex_decomposition_test.cpp
  unit/polygon/region_test.cpp
  unit/geometry/stack_mesher_test.cpp
  unit/kit/print_flat_test.cpp
  unit/chassis/topopt_test.cpp
  unit/report/report_html_test.cpp
)
target_link_libraries(mechfab_tests PRIVATE mechfab_support GTest::gtest_main nlohmann_json::nlohmann_json)
mechfab_warnings(mechfab_tests)
# Test data is found through compile definitions, never the working directory.
target_compile_definitions(mechfab_tests PRIVATE
  MECHFAB_CLI="$<TARGET_FILE:mechfab>")
add_dependencies(mechfab_tests mechfab)
gtest_discover_tests(mechfab_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# The include check the build runs (cmake/check_includes.cmake) fails on a tree with breaches.
add_test(NAME IncludeBoundaries.ABreachIsNamedAndStopsTheBuild
  COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/check_includes.cmake
          -DFIXTURE=${PROJECT_SOURCE_DIR}/tests/fixtures/include_boundaries
          -P ${PROJECT_SOURCE_DIR}/tests/include_boundaries_test.cmake)
set_tests_properties(IncludeBoundaries.ABreachIsNamedAndStopsTheBuild PROPERTIES LABELS "unit")

# Simulation and observation tests on whole scenes: slower, labelled "scene".
add_executable(mechfab_scene_tests
  unit/sim/simulate_test.cpp
  unit/analysis/observe_test.cpp
  unit/layout/layout_test.cpp
  unit/geometry/geometry_test.cpp
  unit/geometry/drive_test.cpp
  unit/geometry/plan_test.cpp
  unit/pipeline/slicer_test.cpp
  unit/chassis/chassis_test.cpp
  unit/verify/verify_test.cpp
  unit/pipeline/deadline_test.cpp
  unit/io/stage_io_test.cpp
)
target_link_libraries(mechfab_scene_tests PRIVATE mechfab_support GTest::gtest_main nlohmann_json::nlohmann_json)
mechfab_warnings(mechfab_scene_tests)
target_compile_definitions(mechfab_scene_tests PRIVATE
  MECHFAB_CLI="$<TARGET_FILE:mechfab>")
add_dependencies(mechfab_scene_tests mechfab)
gtest_discover_tests(mechfab_scene_tests PROPERTIES LABELS "scene" TIMEOUT 600 DISCOVERY_TIMEOUT 60)

# The HTML report opened from disk in headless Chromium (Debian's chromium, driven by
# playwright-core from report/node_modules): labelled "browser", run by default.
add_executable(mechfab_browser_tests unit/report/report_browser_test.cpp)
target_link_libraries(mechfab_browser_tests PRIVATE mechfab_support GTest::gtest_main nlohmann_json::nlohmann_json)
mechfab_warnings(mechfab_browser_tests)
target_compile_definitions(mechfab_browser_tests PRIVATE
  MECHFAB_CLI="$<TARGET_FILE:mechfab>")
add_dependencies(mechfab_browser_tests mechfab)
gtest_discover_tests(mechfab_browser_tests PROPERTIES LABELS "browser" TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# Hostile inputs through the real `mechfab build` (issue 8): exit codes, messages, time
# bounds, no partial output. Labelled "e2e"; the tests scale their own time bounds under
# ASan, and timeout(1) around every run turns a hang into a failure before this TIMEOUT.
add_executable(mechfab_e2e_tests e2e/hostile_inputs_test.cpp)
target_link_libraries(mechfab_e2e_tests PRIVATE mechfab_support GTest::gtest_main nlohmann_json::nlohmann_json)
mechfab_warnings(mechfab_e2e_tests)
target_compile_definitions(mechfab_e2e_tests PRIVATE
  MECHFAB_CLI="$<TARGET_FILE:mechfab>")
add_dependencies(mechfab_e2e_tests mechfab)
gtest_discover_tests(mechfab_e2e_tests PROPERTIES LABELS "e2e" TIMEOUT 1800 DISCOVERY_TIMEOUT 60)

# Pinned outcomes of whole builds (issues 13, 14), through the real binary: the bundled
# examples against tests/golden/examples.json (label "golden") and the 51 real saves in
# ../shared/scenes/algodoo against tests/golden/real_saves.json (label "real"). Whole-build
# suites over many scenes run in the Release build only (too slow under ASan).
if(NOT MECHFAB_SANITIZE)
  foreach(suite golden real zoo)
    add_executable(mechfab_${suite}_tests e2e/outcomes_test.cpp)
    target_link_libraries(mechfab_${suite}_tests PRIVATE mechfab_support GTest::gtest_main nlohmann_json::nlohmann_json)
    mechfab_warnings(mechfab_${suite}_tests)
    target_compile_definitions(mechfab_${suite}_tests PRIVATE
      MECHFAB_CLI="$<TARGET_FILE:mechfab>")
    add_dependencies(mechfab_${suite}_tests mechfab)
  endforeach()
  gtest_discover_tests(mechfab_golden_tests TEST_FILTER "Examples/Golden*:GoldenLayering.*" PROPERTIES LABELS "golden" TIMEOUT 900 DISCOVERY_TIMEOUT 60)
  # RUN_SERIAL: each save has --time-limit-s 60, and builds near that limit (test-scene1 takes
  # 42 s alone) must not run out because other tests share the two cores.
  gtest_discover_tests(mechfab_zoo_tests TEST_FILTER "Zoo/*:ZooFile.*:ZooLayering.*:ZooSizes.*" PROPERTIES LABELS "zoo" TIMEOUT 600 DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(mechfab_real_tests TEST_FILTER "Shared/Real.*:Real.*" PROPERTIES LABELS "real" RUN_SERIAL TRUE TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endif()

# examples/ and examples/zoo/ are what the scene library makes (build/mechfab-scenes, under
# a second; label "golden", and under ASan too, which checks the library's memory use).
add_test(NAME Examples.AreWhatTheGeneratorsMake
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/generated_examples
          -DGENERATOR=$<TARGET_FILE:mechfab-scenes> -P ${PROJECT_SOURCE_DIR}/tests/generated_examples_test.cmake)
set_tests_properties(Examples.AreWhatTheGeneratorsMake PROPERTIES LABELS "golden" TIMEOUT 300)
