# The synthetic scene generator: a small library (for tests and benchmarks) and a tool.
add_library(footholds_scenes STATIC scenes.cpp)
target_compile_features(footholds_scenes PUBLIC cxx_std_17)
target_include_directories(footholds_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(footholds_scenes PUBLIC footholds::perception)
target_compile_options(footholds_scenes PRIVATE -Wall -Wextra -Wpedantic)

add_executable(footholds-scene scene_generator.cpp)
target_link_libraries(footholds-scene PRIVATE footholds_scenes footholds::pipeline CLI11::CLI11
                                              nlohmann_json::nlohmann_json)
install(TARGETS footholds-scene RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
