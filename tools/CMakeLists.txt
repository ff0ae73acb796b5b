# The footholds command-line tool: parse flags, call the pipeline, map errors to exit codes.
add_library(footholds_cli STATIC cli.cpp)
target_compile_features(footholds_cli PUBLIC cxx_std_17)
target_compile_options(footholds_cli PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(footholds_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(footholds_cli PUBLIC footholds::pipeline PRIVATE CLI11::CLI11)
target_compile_definitions(footholds_cli PRIVATE FOOTHOLDS_VERSION="${PROJECT_VERSION}")

add_executable(footholds main.cpp)
target_link_libraries(footholds PRIVATE footholds_cli)
install(TARGETS footholds RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
