# The footholds package as an outside project sees it. Installs the built project into
# WORK_DIR/prefix, then builds and runs the consumer project (tests/install/consumer) twice:
# against the install prefix and against the build tree. Also: only public headers are
# installed and each compiles on its own; an unknown component fails find_package. Fails on
# any step. The consumer gets the build's own compilers, compiler and linker flags (a
# sanitizer build needs them).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()

# The installed CLI, where it finds its modules (lib/footholds): a run with images loads the
# image module too.
if(EXISTS ${WORK_DIR}/prefix/bin/footholds AND STAIRS)
  execute_process(COMMAND ${WORK_DIR}/prefix/bin/footholds run ${STAIRS} --com 1.6,0.85,1.5
                          --vel 1.2,0,0 --out ${WORK_DIR}/cli_run -q
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK_DIR}/cli_run/report.png
     OR NOT EXISTS ${WORK_DIR}/cli_run/topdown.png)
    message(FATAL_ERROR "the installed footholds did not write its images (${rc}): ${err}")
  endif()
endif()

# The Python module, where Debian's python3 looks under the prefix, importable from there.
if(PYTHON AND PYTHON_DIR)
  file(GLOB py_modules ${WORK_DIR}/prefix/${PYTHON_DIR}/footholds*.so)
  if(NOT py_modules)
    message(FATAL_ERROR "the Python module is not installed in ${PYTHON_DIR}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK_DIR}/prefix/${PYTHON_DIR}
                          ${PYTHON} -c "import footholds; print(footholds.__file__)"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^${WORK_DIR}/prefix/")
    message(FATAL_ERROR "importing the installed Python module failed (${rc}): ${out} ${err}")
  endif()
endif()

# Public headers only; a source that includes each one as <footholds/...>.
set(inc ${WORK_DIR}/prefix/include)
file(GLOB_RECURSE headers RELATIVE ${inc} ${inc}/*.h)
foreach(internal perception/atomic_file.h perception/edges.h pipeline/files.h
                 pipeline/json_util.h pipeline/capture_json.h)
  if(EXISTS ${inc}/footholds/${internal})
    message(FATAL_ERROR "internal header installed: ${internal}")
  endif()
endforeach()
list(LENGTH headers n)
if(n LESS 25)
  message(FATAL_ERROR "only ${n} headers installed: ${headers}")
endif()
set(all "// generated: every installed header\n")
foreach(h ${headers})
  if(NOT h MATCHES "^footholds/")
    message(FATAL_ERROR "header outside include/footholds: ${h}")
  endif()
  string(APPEND all "#include <${h}>\n")
endforeach()
file(WRITE ${WORK_DIR}/all_headers.cpp "${all}")

function(consumer name)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/${name} -G ${GENERATOR}
                          -DCMAKE_BUILD_TYPE=Release
                          -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_C_COMPILER=${C_COMPILER}
                          "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
                          -DCONSUMER_STAIRS=${STAIRS} -DCONSUMER_ALL_HEADERS=${WORK_DIR}/all_headers.cpp
                          ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configuring the consumer (${name}) failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/${name}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "building the consumer (${name}) failed:\n${out}\n${err}")
  endif()
  foreach(program capture_only consumer)
    execute_process(COMMAND ${WORK_DIR}/${name}/${program} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${program} (${name}) failed (${rc}): ${out}")
    endif()
    message(STATUS "${program} (${name}): ${out}")
  endforeach()
endfunction()

consumer(installed -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
consumer(build_tree -Dfootholds_DIR=${BUILD_DIR})

execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/unknown -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCONSUMER_UNKNOWN_COMPONENT=ON
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "unknown component 'warp_drive'")
  message(FATAL_ERROR "an unknown component did not fail find_package clearly:\n${out}\n${err}")
endif()
