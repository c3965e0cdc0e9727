# The boundaries of the house, checked on every build (issue 17, item 3): each third-party
# library is included by its one adapter and nowhere else in src/, include/ and app/. Debian
# installs their headers in /usr/include, where every file can reach them, so the include
# paths cannot keep them apart: this check does, and the build stops on a breach.
#   cmake -DROOT=<source dir> -P cmake/check_includes.cmake
# Each rule: a name, a regular expression on the included path, and the files allowed to
# include it (paths relative to ROOT; a trailing / allows a whole room). fmt and the standard
# library are everyone's.
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_includes: -DROOT=<source dir> is needed")
endif()
get_filename_component(ROOT "${ROOT}" ABSOLUTE)

set(rules
  "Z3|^z3(\\+\\+)?\\.h$|src/layout/z3_solver.cpp"
  "CBC|^(coin/|Cbc|Clp|Coin|Osi)|src/layout/cbc_solver.cpp"
  "Box2D|^box2d/|src/sim/box2d_adapter.cpp"
  "Clipper|^(polyclipping/|clipper\\.hpp$)|src/polygon/clipper_adapter.cpp"
  "CGAL|^CGAL/|src/geometry/cgal_adapter.cpp"
  "Eigen and CHOLMOD|^(Eigen/|eigen3/|suitesparse/|cholmod[a-z_]*\\.h$)|src/chassis/cholmod_adapter.cpp"
  "lib3mf|^(lib3mf|Model/COM/|NMR_)|src/io/threemf_adapter.cpp"
  "libzip|^zip(conf)?\\.h$|src/scene/phz_archive.cpp"
  "zlib|^zlib\\.h$|src/io/png_io.cpp"
  "cpp-httplib|^httplib\\.h$|src/serve/http_server.cpp"
  "CLI11|^CLI/|app/main.cpp"
  "nlohmann-json|^nlohmann/|src/io/,src/scene/scene_json.cpp,src/sim/trajectory_json.cpp,src/analysis/observations_io.cpp,src/layout/layout_io.cpp,src/geometry/geometry_io.cpp,src/kit/kit_pack.cpp,src/report/report_html.cpp,src/serve/http_server.cpp")

file(GLOB_RECURSE sources RELATIVE "${ROOT}"
  "${ROOT}/src/*.cpp" "${ROOT}/src/*.hpp" "${ROOT}/include/*.hpp" "${ROOT}/app/*.cpp")
list(SORT sources)
set(breaches "")
foreach(rel IN LISTS sources)
  file(STRINGS "${ROOT}/${rel}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  if(NOT lines)
    continue()
  endif()
  file(READ "${ROOT}/${rel}" content)
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"].*$" "\\1" header "${line}")
    foreach(rule IN LISTS rules)
      string(REPLACE "|" ";" parts "${rule}")
      list(GET parts 0 name)
      list(LENGTH parts n)
      math(EXPR last "${n} - 1")
      list(GET parts ${last} allowed)
      list(REMOVE_AT parts 0 ${last})
      string(JOIN "|" pattern ${parts})
      if(NOT header MATCHES "${pattern}")
        continue()
      endif()
      set(ok FALSE)
      string(REPLACE "," ";" allowed_list "${allowed}")
      foreach(a IN LISTS allowed_list)
        string(LENGTH "${a}" alen)
        string(SUBSTRING "${rel}" 0 ${alen} head)
        if(rel STREQUAL a OR (a MATCHES "/$" AND head STREQUAL a))
          set(ok TRUE)
        endif()
      endforeach()
      if(NOT ok)
        string(FIND "${content}" "${line}" at)
        string(SUBSTRING "${content}" 0 ${at} before)
        string(REGEX MATCHALL "\n" newlines "${before}")
        list(LENGTH newlines count)
        math(EXPR lineno "${count} + 1")
        string(REPLACE "," " or " where "${allowed}")
        string(APPEND breaches "\n  ${rel}:${lineno}: includes <${header}> (${name}): only ${where} may, its adapter")
      endif()
    endforeach()
  endforeach()
endforeach()
if(breaches)
  message(FATAL_ERROR "a third-party header is included outside its adapter:${breaches}\n"
                      "Call the adapter's functions instead (see docs/ARCHITECTURE.md, \"Boundaries\").")
endif()
list(LENGTH sources checked)
message(STATUS "include boundaries: ${checked} files, every third-party header in its adapter")
