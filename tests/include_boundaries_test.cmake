# cmake/check_includes.cmake on a small tree with two breaches and two allowed includes:
# it must fail, name each breach with file:line and its library, and pass the allowed ones.
#   cmake -DSCRIPT=<check_includes.cmake> -DFIXTURE=<tree> -P tests/include_boundaries_test.cmake
execute_process(COMMAND "${CMAKE_COMMAND}" -DROOT=${FIXTURE} -P "${SCRIPT}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "the check passed a tree that includes Z3 and CGAL outside their adapters:\n${out}${err}")
endif()
foreach(want "src/verify/leak.cpp:3: includes <z3++.h> (Z3): only src/layout/z3_solver.cpp may"
             "include/mechfab/leaky.hpp:5: includes <CGAL/Surface_mesh.h> (CGAL): only src/geometry/cgal_adapter.cpp may")
  string(FIND "${err}" "${want}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the check did not say \"${want}\":\n${err}")
  endif()
endforeach()
foreach(allowed "src/layout/z3_solver.cpp:" "src/io/dump.cpp:")
  string(FIND "${err}" "${allowed}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the check refused an allowed include (${allowed}):\n${err}")
  endif()
endforeach()
message(STATUS "include boundaries: both breaches found, the allowed includes passed")
