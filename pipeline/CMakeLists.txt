# Configuration, the end-to-end run, file formats (JSON), reports, batch runs.
find_package(yaml-cpp REQUIRED)
footholds_library(pipeline
  SOURCES capture_io.cpp config.cpp files.cpp json_util.cpp profile_io.cpp terrain_io.cpp
  HEADERS capture_io.h config.h files.h profile_io.h terrain_io.h)
target_link_libraries(footholds_pipeline
  PUBLIC footholds::capture footholds::terrain2d footholds::perception
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
