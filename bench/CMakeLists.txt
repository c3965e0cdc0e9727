find_package(benchmark REQUIRED)
add_executable(mechfab_bench read_scene_bench.cpp pipeline_bench.cpp layout_bench.cpp geometry_bench.cpp chassis_bench.cpp verify_bench.cpp)
target_link_libraries(mechfab_bench PRIVATE mechfab_core benchmark::benchmark)
target_compile_definitions(mechfab_bench PRIVATE MECHFAB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                                                 MECHFAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mechfab_warnings(mechfab_bench)
