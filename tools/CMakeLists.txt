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

add_library(footholds_cli STATIC cli.cpp library_output.cpp)
target_compile_features(footholds_cli PUBLIC cxx_std_17)
target_compile_options(footholds_cli PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(footholds_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(footholds_cli PUBLIC footholds::pipeline footholds_args ${CMAKE_DL_LIBS}
                                    PRIVATE CLI11::CLI11)
target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}"
                                                 FOOTHOLDS_MODULE_DIR="${FOOTHOLDS_MODULE_DIR}")

# footholds_cloud_module(TARGET FILE [objects...]): the cloud commands as a loadable module.
function(footholds_cloud_module target file)
  # report_dispatch.cpp ahead of the pipeline library: the images' OpenCV is loaded on demand.
  add_library(${target} MODULE cloud.cpp ${PROJECT_SOURCE_DIR}/pipeline/report_dispatch.cpp
                               ${ARGN})
  target_compile_definitions(${target} PRIVATE FOOTHOLDS_REPORT_MODULE)
  target_link_libraries(${target} PRIVATE ${CMAKE_DL_LIBS})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${file} SUFFIX ".so"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  target_compile_definitions(${target} PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}")
  target_link_libraries(${target} PRIVATE footholds::pipeline footholds_args)
  # The static libraries' symbols stay inside the module (fewer relocations, no interposition).
  target_link_options(${target} PRIVATE -Wl,--as-needed -Wl,--exclude-libs,ALL)
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/footholds)
endfunction()
option(FOOTHOLDS_CLOUD_MODULE
  "Load the cloud commands from a module (the fast start); OFF links them into the binary (the sanitizer and fuzzing builds: LeakSanitizer cannot follow the thread-local storage of dlopen'd libraries)" ON)
if(FOOTHOLDS_CLOUD_MODULE)
  # Two modules when bags can be read: footholds-cloud.so refuses them (no_bag.cpp is linked
  # ahead of the perception library, so no ROS library is loaded: rosbag brings libpython
  # through rospack), footholds-cloud-bag.so reads them (for .bag inputs and batch runs).
  if(TARGET footholds_perception_no_bag)
    footholds_cloud_module(footholds_cloud footholds-cloud
                           $<TARGET_OBJECTS:footholds_perception_no_bag>)
    footholds_cloud_module(footholds_cloud_bag footholds-cloud-bag)
    set(FOOTHOLDS_CLOUD_MODULES footholds_cloud footholds_cloud_bag)
    target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_BAG_MODULE)
  else()
    footholds_cloud_module(footholds_cloud footholds-cloud)
    set(FOOTHOLDS_CLOUD_MODULES footholds_cloud)
  endif()
  # The images' renderers, loaded by the cloud modules when a run writes images.
  # (no_bag.cpp ahead of the perception library, as in footholds-cloud.so: no ROS library.)
  if(TARGET footholds_perception_no_bag)
    add_library(footholds_report_module MODULE report_module.cpp
                $<TARGET_OBJECTS:footholds_perception_no_bag>)
  else()
    add_library(footholds_report_module MODULE report_module.cpp)
  endif()
  set_target_properties(footholds_report_module PROPERTIES PREFIX "" OUTPUT_NAME footholds-report
    SUFFIX ".so" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
  target_compile_options(footholds_report_module PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(footholds_report_module PRIVATE footholds_report)
  target_link_options(footholds_report_module PRIVATE -Wl,--as-needed -Wl,--exclude-libs,ALL)
  install(TARGETS footholds_report_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/footholds)
  list(APPEND FOOTHOLDS_CLOUD_MODULES footholds_report_module)
else()
  target_sources(footholds_cli PRIVATE cloud.cpp)
  target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_CLOUD_LINKED)
endif()

# `footholds verify` (DART): a module of its own, footholds-verify.so, when DART was found.
if(TARGET footholds_verify)
  if(FOOTHOLDS_CLOUD_MODULE)
    add_library(footholds_verify_module MODULE verify_module.cpp)
    set_target_properties(footholds_verify_module PROPERTIES PREFIX "" OUTPUT_NAME footholds-verify
      SUFFIX ".so" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
    target_compile_options(footholds_verify_module PRIVATE -Wall -Wextra -Wpedantic)
    target_compile_definitions(footholds_verify_module PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}")
    target_include_directories(footholds_verify_module PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(footholds_verify_module PRIVATE footholds_verify)
    target_link_options(footholds_verify_module PRIVATE -Wl,--as-needed -Wl,--exclude-libs,ALL)
    install(TARGETS footholds_verify_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/footholds)
    target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_HAVE_VERIFY)
    list(APPEND FOOTHOLDS_CLOUD_MODULES footholds_verify_module)
  else()
    target_sources(footholds_cli PRIVATE verify_module.cpp)
    target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_VERIFY_LINKED)
    target_link_libraries(footholds_cli PRIVATE footholds_verify)
  endif()
endif()

add_executable(footholds main.cpp)
target_link_libraries(footholds PRIVATE footholds_cli)
target_link_options(footholds PRIVATE -Wl,--as-needed)
if(FOOTHOLDS_CLOUD_MODULE)
  add_dependencies(footholds ${FOOTHOLDS_CLOUD_MODULES})  # not whole without its modules
endif()
install(TARGETS footholds RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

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
