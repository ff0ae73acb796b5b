# footholds_library(NAME [COMPONENT comp] SOURCES... [HEADERS h...]): one module = one library
# target footholds_<NAME> with the alias footholds::<NAME>, C++17, warnings, installed and
# exported in the package component `comp` (default NAME; see footholdsConfig.cmake.in).
# Headers are included as "<module>/<name>.h" from the source tree and as either
# <footholds/<module>/<name>.h> or "<module>/<name>.h" from the build tree's export and the
# install prefix. Only HEADERS are installed: the module's public API (internal headers stay out).
function(footholds_library name)
  cmake_parse_arguments(ARG "" "COMPONENT" "SOURCES;HEADERS" ${ARGN})
  set(target footholds_${name})
  if(NOT ARG_COMPONENT)
    set(ARG_COMPONENT ${name})
  endif()
  if(ARG_SOURCES)
    add_library(${target} ${ARG_SOURCES})
    set(scope PUBLIC)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(footholds::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME footholds_${name})
  target_compile_features(${target} ${scope} cxx_std_17)
  if(ARG_SOURCES)
    set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${target} PRIVATE
      $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow>)
  endif()
  # The build tree's <footholds/module/...> spelling: a link to the module's source folder.
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/footholds)
  if(NOT EXISTS ${PROJECT_BINARY_DIR}/include/footholds/${name})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/footholds/${name}
         SYMBOLIC)
  endif()
  target_include_directories(${target} ${scope}
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/footholds>)
  footholds_export(${ARG_COMPONENT} ${target})
  if(ARG_HEADERS)
    install(FILES ${ARG_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/footholds/${name})
  endif()
endfunction()

# footholds_export(comp target...): installs the targets into the export set of package
# component `comp` (footholds_<comp>Targets), remembered for the package files.
function(footholds_export comp)
  install(TARGETS ${ARGN} EXPORT footholds_${comp}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  get_property(comps GLOBAL PROPERTY FOOTHOLDS_COMPONENTS)
  if(NOT comp IN_LIST comps)
    set_property(GLOBAL APPEND PROPERTY FOOTHOLDS_COMPONENTS ${comp})
  endif()
endfunction()
