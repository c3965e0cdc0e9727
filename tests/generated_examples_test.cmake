# examples/ and examples/zoo/ are what the scene library makes (issue 17, item 5):
# build/mechfab-scenes writes each into a fresh directory under the build tree, and every
# file there must equal the bundled one byte for byte, with no file missing or extra on
# either side. The zoo's README is written from tests/golden/zoo.json, so this also keeps it
# in step with what the zoo test pins.
#   cmake -DSOURCE=<project root> -DWORK=<scratch dir> -DGENERATOR=<build/mechfab-scenes> -P tests/generated_examples_test.cmake
find_program(DIFF diff REQUIRED)
file(REMOVE_RECURSE "${WORK}")
foreach(what examples zoo)
  if(what STREQUAL "examples")
    set(dir examples)
    set(extra --quiet)
  else()
    set(dir examples/zoo)
    set(extra --golden "${SOURCE}/tests/golden/zoo.json")
  endif()
  set(out "${WORK}/${dir}")
  execute_process(COMMAND "${GENERATOR}" ${what} --out "${out}" ${extra}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "mechfab-scenes ${what} failed (${rc}):\n${log}")
  endif()
  # Subdirectories are other generators' (examples/zoo under examples): compared on their own.
  file(GLOB made RELATIVE "${out}" LIST_DIRECTORIES false "${out}/*")
  file(GLOB bundled RELATIVE "${SOURCE}/${dir}" LIST_DIRECTORIES false "${SOURCE}/${dir}/*")
  list(SORT made)
  list(SORT bundled)
  if(NOT made STREQUAL bundled)
    message(FATAL_ERROR "mechfab-scenes ${what} makes [${made}] but ${dir}/ holds [${bundled}]")
  endif()
  foreach(f IN LISTS made)
    execute_process(COMMAND "${DIFF}" -u "${SOURCE}/${dir}/${f}" "${out}/${f}" RESULT_VARIABLE rc OUTPUT_VARIABLE d)
    if(NOT rc EQUAL 0)
      string(SUBSTRING "${d}" 0 3000 d)
      message(FATAL_ERROR "${dir}/${f} is not what mechfab-scenes ${what} makes (edit the scene library in tools/scenes/, not the file):\n${d}")
    endif()
  endforeach()
  list(LENGTH made n)
  message(STATUS "${dir}/: ${n} files, each what mechfab-scenes ${what} makes")
endforeach()
