# ctest install_package: `cmake --install` the build tree to a fresh prefix, then configure,
# build and run tools/examples against it with find_package(famc), as a user's project would.
# -D: BINARY_DIR SOURCE_DIR WORK_DIR LIBDIR GENERATOR CXX CXX_FLAGS LINKER_FLAGS BUILD_TYPE
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})
foreach(f include/famc/codec/famc.h include/famc/codec/syntax/famc_syntax.h
          ${LIBDIR}/cmake/famc/famcConfig.cmake ${LIBDIR}/cmake/famc/famcTargets.cmake bin/famc)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tools/examples -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/famc_example)
message(STATUS "${run_output}")
if(NOT run_output MATCHES "max error")
  message(FATAL_ERROR "unexpected output: ${run_output}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
