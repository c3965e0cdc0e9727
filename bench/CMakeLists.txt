find_package(benchmark REQUIRED)
add_executable(mechfab_bench read_scene_bench.cpp pipeline_bench.cpp layout_bench.cpp geometry_bench.cpp chassis_bench.cpp verify_bench.cpp)
target_link_libraries(mechfab_bench PRIVATE mechfab_support benchmark::benchmark)
mechfab_warnings(mechfab_bench)

# scripts/bench: the MiniZinc export of the depth model, and the per-stage measuring tool (one
# run of one case per process, JSON on stdout). The synthetic scenes are the scene library's
# (tools/scenes/synthetic.hpp, through mechfab_support).
add_library(mechfab_bench_support STATIC minizinc_export.cpp)
target_include_directories(mechfab_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mechfab_bench_support PUBLIC mechfab_support)
mechfab_warnings(mechfab_bench_support)
add_executable(mechfab_stagebench stage_bench.cpp)
target_link_libraries(mechfab_stagebench PRIVATE mechfab_bench_support nlohmann_json::nlohmann_json)
mechfab_warnings(mechfab_stagebench)

# The MiniZinc export against Z3 on an example (needs minizinc: scripts/deps.sh's test packages).
if(MECHFAB_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(mechfab_bench_tests minizinc_test.cpp)
  target_link_libraries(mechfab_bench_tests PRIVATE mechfab_bench_support GTest::gtest_main)
  mechfab_warnings(mechfab_bench_tests)
  gtest_discover_tests(mechfab_bench_tests PROPERTIES LABELS "bench" TIMEOUT 60 DISCOVERY_TIMEOUT 60)
endif()
