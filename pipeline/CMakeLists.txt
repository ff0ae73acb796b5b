# Configuration, the end-to-end run, file formats (JSON), reports, batch runs.
footholds_library(pipeline
  SOURCES capture_io.cpp files.cpp
  HEADERS capture_io.h files.h)
target_link_libraries(footholds_pipeline
  PUBLIC footholds::capture footholds::terrain2d footholds::perception
  PRIVATE nlohmann_json::nlohmann_json)
