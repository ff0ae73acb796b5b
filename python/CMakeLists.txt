# The footholds Python module (pybind11 from Debian), built against Debian's python3 and
# installed into its dist-packages by `cmake --install`.
# (Python3 is found by the top-level CMakeLists.txt: the tests run the same interpreter.)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "pybind11 not found: install pybind11-dev (or configure with "
                      "-DFOOTHOLDS_WITH_PYTHON=OFF)")
endif()
pybind11_add_module(footholds_python MODULE footholds_module.cpp)
set_target_properties(footholds_python PROPERTIES OUTPUT_NAME footholds)
target_link_libraries(footholds_python PRIVATE footholds::pipeline)
target_compile_definitions(footholds_python PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}")
# Debian's python3 reads /usr/lib/python3/dist-packages and
# /usr/local/lib/python3.X/dist-packages: the one under the install prefix.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_footholds_py_dir "lib/python3/dist-packages")
else()
  set(_footholds_py_dir
      "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
endif()
set(FOOTHOLDS_PYTHON_INSTALL_DIR "${_footholds_py_dir}" CACHE STRING
    "Where cmake --install puts the footholds Python module (relative to the prefix)")
install(TARGETS footholds_python LIBRARY DESTINATION ${FOOTHOLDS_PYTHON_INSTALL_DIR}
        COMPONENT python)
