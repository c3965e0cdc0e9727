# libFuzzer targets (configure with the `fuzz` preset: clang, ASan + UBSan).
# The `fuzz` CTest label runs each for a bounded number of runs, seeded with the real
# scenes of ../shared (extracted by tools/fuzz_seeds.py into the build folder).
set(MECHFAB_FUZZ_RUNS 4000 CACHE STRING "libFuzzer -runs per target in the test suite")
set(seeds "${CMAKE_BINARY_DIR}/fuzz-seeds")

add_test(NAME fuzz.seeds
         COMMAND python3 "${PROJECT_SOURCE_DIR}/tools/fuzz_seeds.py" "${PROJECT_SOURCE_DIR}/../shared/scenes/algodoo"
                 "${PROJECT_SOURCE_DIR}/examples" "${seeds}")
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS fuzz)

foreach(target IN ITEMS fuzz_thyme fuzz_phz fuzz_scene_json)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mechfab_core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  mechfab_warnings(${target})
endforeach()

function(mechfab_fuzz_test target corpus)
  # A fresh work corpus each run: new inputs go there, the seeds stay untouched.
  add_test(NAME fuzz.${target}
           COMMAND sh -c "rm -rf '${CMAKE_BINARY_DIR}/fuzz-work/${target}' && mkdir -p '${CMAKE_BINARY_DIR}/fuzz-work/${target}' && exec '$<TARGET_FILE:${target}>' -runs=${MECHFAB_FUZZ_RUNS} -max_len=32768 -timeout=10 -rss_limit_mb=2048 -seed=1 -print_final_stats=1 '${CMAKE_BINARY_DIR}/fuzz-work/${target}' '${seeds}/${corpus}'")
  set_tests_properties(fuzz.${target} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz TIMEOUT 900)
endfunction()
mechfab_fuzz_test(fuzz_thyme thyme)
mechfab_fuzz_test(fuzz_phz phz)
mechfab_fuzz_test(fuzz_scene_json json)
