# The footholds command-line tool: parse flags, run a command, map errors to exit codes.
# Two parts (docs/ARCHITECTURE.md, "Start-up"): the binary runs the commands that read no
# cloud (capture, terrain, config, --version, --help) and loads no PCL, OctoMap or OpenCV;
# the cloud commands (slice, run, batch) live in the module footholds-cloud.so, which the
# binary loads only for them. Static libraries plus --as-needed keep each part's shared
# libraries to what its code calls.
add_library(footholds_args STATIC args.cpp)
target_compile_features(footholds_args PUBLIC cxx_std_17)
set_target_properties(footholds_args PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(footholds_args PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(footholds_args PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(footholds_args PUBLIC footholds::common)

# Where `cmake --install` puts the module, relative to the binary's folder.
file(RELATIVE_PATH FOOTHOLDS_MODULE_DIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/footholds)

add_library(footholds_cli STATIC cli.cpp)
target_compile_features(footholds_cli PUBLIC cxx_std_17)
target_compile_options(footholds_cli PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(footholds_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(footholds_cli PUBLIC footholds::pipeline footholds_args ${CMAKE_DL_LIBS}
                                    PRIVATE CLI11::CLI11)
target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}"
                                                 FOOTHOLDS_MODULE_DIR="${FOOTHOLDS_MODULE_DIR}")

add_library(footholds_cloud MODULE cloud.cpp)
set_target_properties(footholds_cloud PROPERTIES PREFIX "" OUTPUT_NAME footholds-cloud
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
target_compile_options(footholds_cloud PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(footholds_cloud PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}")
target_link_libraries(footholds_cloud PRIVATE footholds::pipeline footholds_args)
# The static libraries' symbols stay inside the module (fewer relocations, no interposition).
target_link_options(footholds_cloud PRIVATE -Wl,--as-needed -Wl,--exclude-libs,ALL)

add_executable(footholds main.cpp)
target_link_libraries(footholds PRIVATE footholds_cli)
target_link_options(footholds PRIVATE -Wl,--as-needed)
add_dependencies(footholds footholds_cloud)  # the binary is not whole without its module
install(TARGETS footholds RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS footholds_cloud LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/footholds)

# tools/startup_benchmark.py times the binary's start-up against this program, built the same way.
if(FOOTHOLDS_BUILD_BENCHMARKS)
  add_executable(startup_baseline startup_baseline.cpp)
  if(BUILD_TESTING)
    find_package(Python3 COMPONENTS Interpreter)
    if(Python3_Interpreter_FOUND)
      add_test(NAME benchmark.startup_smoke
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/startup_benchmark.py
                       --build ${PROJECT_BINARY_DIR} --reps 3)
    endif()
  endif()
endif()
