# The report's three.js comes from the npm registry, never from git: `npm ci` of report/
# (package-lock.json pins three and the browser test's playwright-core), then
# embed_report_js.cmake turns three.min.js and OrbitControls.js into a generated C++ source.
# Running npm ci here (not only in scripts/build) keeps every build folder (release, asan,
# fuzz, a developer's `cmake --build`) complete from a clean clone.
find_program(MECHFAB_NPM npm)
if(NOT MECHFAB_NPM)
  message(FATAL_ERROR "npm is needed to fetch three.js for the report (scripts/build installs it)")
endif()
set(MECHFAB_REPORT_DIR "${PROJECT_SOURCE_DIR}/report")
set(MECHFAB_REPORT_MODULES "${MECHFAB_REPORT_DIR}/node_modules")
add_custom_command(
  OUTPUT "${MECHFAB_REPORT_MODULES}/.package-lock.json"
  COMMAND "${MECHFAB_NPM}" ci --prefix "${MECHFAB_REPORT_DIR}" --prefer-offline --no-audit --no-fund --loglevel=error
  DEPENDS "${MECHFAB_REPORT_DIR}/package.json" "${MECHFAB_REPORT_DIR}/package-lock.json"
  COMMENT "npm ci in report/ (three.js for the report, playwright-core for the browser test)"
  VERBATIM)
set(MECHFAB_REPORT_JS_CPP "${CMAKE_BINARY_DIR}/generated/report_js.cpp")
add_custom_command(
  OUTPUT "${MECHFAB_REPORT_JS_CPP}"
  COMMAND "${CMAKE_COMMAND}" "-DTHREE_DIR=${MECHFAB_REPORT_MODULES}/three"
          "-DHEADER=${PROJECT_SOURCE_DIR}/src/report/report_js.hpp" "-DOUT=${MECHFAB_REPORT_JS_CPP}"
          -P "${PROJECT_SOURCE_DIR}/cmake/embed_report_js.cmake"
  DEPENDS "${MECHFAB_REPORT_MODULES}/.package-lock.json" "${PROJECT_SOURCE_DIR}/cmake/embed_report_js.cmake"
  COMMENT "Embedding three.js into report_js.cpp"
  VERBATIM)
