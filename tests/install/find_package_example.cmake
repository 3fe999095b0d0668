# ctest script (cmake -P): installs the build into a fresh prefix, configures and builds
# examples/ against it with find_package(screwdem) only, and runs the example, which compares a
# free fall with z0 - g t^2 / 2 and its kinetic energy with sum(m (g t)^2 / 2) and exits non-zero
# when they differ. Checks that the installed package is complete: headers, libraries, targets,
# and that every dependency of the installed targets is found by screwdemConfig.cmake.
# Variables: BINARY_DIR (screwdem build), SOURCE_DIR (repository), WORK_DIR (scratch).
foreach(v BINARY_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "pass -D${v}=...")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})
foreach(f include/screwdem/sim/simulation.hpp bin/screwdem lib/cmake/screwdem/screwdemConfig.cmake
          lib/cmake/screwdem/screwdemConfigVersion.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
# Only the installed prefix is on the search path: nothing may come from the source or build tree.
run_step("configure example" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${WORK_DIR}/build
         -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run_step("build example" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("run example" ${WORK_DIR}/build/free_fall ${SOURCE_DIR}/examples/free_fall.toml)
message(STATUS "${step_output}")
# The example's own check decides; make sure it compared all three particles.
string(REGEX MATCHALL "particle [0-9]+:" lines "${step_output}")
list(LENGTH lines n)
if(NOT n EQUAL 3)
  message(FATAL_ERROR "expected 3 particles in the example's output, got ${n}")
endif()
# The installed CLI runs too.
run_step("installed screwdem --version" ${prefix}/bin/screwdem --version)
