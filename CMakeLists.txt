cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's PCL config needs MPI's C component found first.
project(footholds VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Capture-point footholds from recorded point clouds")

include(CTest)  # BUILD_TESTING, default ON
# C++17 for every target, whatever the compiler's default (clang 14's is C++14).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(FOOTHOLDS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FOOTHOLDS_CAPTURE_ONLY "Build only the dependency-free capture core (and its tests)" OFF)
option(FOOTHOLDS_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; see tools/fuzz.sh)" OFF)
option(FOOTHOLDS_WITH_PYTHON "Build the Python module (needs pybind11-dev, python3-dev)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(FOOTHOLDS_CCACHE ccache)
if(FOOTHOLDS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${FOOTHOLDS_CCACHE}")
  set(CMAKE_C_COMPILER_LAUNCHER "${FOOTHOLDS_CCACHE}")
endif()

include(GNUInstallDirs)
include(cmake/FootholdsTarget.cmake)

if(FOOTHOLDS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(common)
add_subdirectory(capture)
if(NOT FOOTHOLDS_CAPTURE_ONLY)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 2 REQUIRED)
  add_subdirectory(terrain2d)
  add_subdirectory(perception)
  add_subdirectory(pipeline)
  # The physics engine of `footholds verify` (sim/): optional, the command says when it is missing.
  find_package(DART 6.10 QUIET CONFIG)
  if(DART_FOUND)
    add_subdirectory(sim)
  else()
    message(STATUS "footholds: DART (libdart-dev) not found: footholds verify is not built")
  endif()
  add_subdirectory(tools)
  add_subdirectory(datasets)
  if(FOOTHOLDS_WITH_PYTHON)
    if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
      set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, not a python3 earlier on PATH
    endif()
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
    add_subdirectory(python)
  endif()
endif()

if(FOOTHOLDS_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

# The package: find_package(footholds [COMPONENTS capture terrain2d perception pipeline]) from
# the install prefix (lib/cmake/footholds) or from this build tree (footholds_DIR=<build>).
# One export set per component; footholdsConfig.cmake finds each one's dependencies.
include(CMakePackageConfigHelpers)
get_property(FOOTHOLDS_COMPONENTS GLOBAL PROPERTY FOOTHOLDS_COMPONENTS)
foreach(comp ${FOOTHOLDS_COMPONENTS})
  install(EXPORT footholds_${comp}Targets NAMESPACE footholds::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footholds)
  export(EXPORT footholds_${comp}Targets NAMESPACE footholds::
         FILE ${PROJECT_BINARY_DIR}/footholds_${comp}Targets.cmake)
endforeach()
configure_package_config_file(cmake/footholdsConfig.cmake.in
  ${PROJECT_BINARY_DIR}/footholdsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footholds)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/footholdsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/footholdsConfig.cmake
              ${PROJECT_BINARY_DIR}/footholdsConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/footholds)
