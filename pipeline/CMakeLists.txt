# Configuration, the end-to-end run, file formats (JSON), reports, batch runs.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)  # the reports' encoder (libpng: no imgcodecs at run time)
footholds_library(pipeline
  SOURCES atlas.cpp batch.cpp capture_io.cpp config.cpp files.cpp json_util.cpp perception_json.cpp
          profile_io.cpp report.cpp run.cpp terrain_io.cpp
  HEADERS atlas.h batch.h capture_io.h config.h profile_io.h report.h run.h terrain_io.h)
target_link_libraries(footholds_pipeline
  PUBLIC footholds::capture footholds::terrain2d footholds::perception
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp ${OpenCV_LIBS} PNG::PNG)
target_include_directories(footholds_pipeline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
find_package(Threads REQUIRED)
target_link_libraries(footholds_pipeline PRIVATE Threads::Threads)

if(FOOTHOLDS_BUILD_BENCHMARKS)
  set(FOOTHOLDS_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/datasets/real")  # in the repository
  add_executable(run_benchmark run_benchmark.cpp)
  target_link_libraries(run_benchmark PRIVATE footholds::pipeline footholds_scenes)
  target_compile_definitions(run_benchmark PRIVATE FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA_DIR}")
  if(BUILD_TESTING)
    add_test(NAME benchmark.run_smoke COMMAND run_benchmark --quick)
  endif()
endif()

if(FOOTHOLDS_BUILD_BENCHMARKS)
  add_executable(atlas_benchmark atlas_benchmark.cpp)
  target_link_libraries(atlas_benchmark PRIVATE footholds::pipeline footholds_scenes)
  target_compile_definitions(atlas_benchmark PRIVATE
    FOOTHOLDS_REAL_DATA="${PROJECT_SOURCE_DIR}/datasets/real"
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>")
  add_dependencies(atlas_benchmark footholds)
  if(BUILD_TESTING)
    add_test(NAME benchmark.atlas_smoke COMMAND atlas_benchmark --quick)
  endif()
  add_executable(batch_benchmark batch_benchmark.cpp)
  target_link_libraries(batch_benchmark PRIVATE footholds::pipeline footholds_scenes)
  if(BUILD_TESTING)
    add_test(NAME benchmark.batch_smoke COMMAND batch_benchmark 2)
  endif()
endif()
