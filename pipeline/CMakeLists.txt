# Configuration, the end-to-end run, file formats (JSON), reports, batch runs.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)  # the images' encoder (libpng: no imgcodecs at run time)

# PNG encoding (libpng), for the images and the atlas's raster layers.
add_library(footholds_png STATIC png.cpp)
set_target_properties(footholds_png PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_compile_features(footholds_png PUBLIC cxx_std_17)
target_compile_options(footholds_png PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
target_link_libraries(footholds_png PUBLIC footholds::perception footholds::capture PNG::PNG)
footholds_export(pipeline footholds_png)

# The image renderers (OpenCV): linked into programs that link the pipeline library, loaded
# on demand by the CLI's cloud module from footholds-report.so (report_backend.h).
add_library(footholds_report STATIC report.cpp)
set_target_properties(footholds_report PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_compile_features(footholds_report PUBLIC cxx_std_17)
target_compile_options(footholds_report PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
target_link_libraries(footholds_report PUBLIC footholds::perception footholds::capture
                      PRIVATE footholds_png ${OpenCV_LIBS})
target_include_directories(footholds_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
footholds_export(pipeline footholds_report)

footholds_library(pipeline
  SOURCES atlas.cpp batch.cpp capture_io.cpp config.cpp files.cpp json_util.cpp perception_json.cpp
          profile_io.cpp report_dispatch.cpp run.cpp terrain_io.cpp
  HEADERS atlas.h batch.h capture_io.h config.h profile_io.h report.h run.h terrain_io.h)
target_link_libraries(footholds_pipeline
  PUBLIC footholds::capture footholds::terrain2d footholds::perception footholds_report
         footholds_png
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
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
  # A frame to footholds on one core, each run a fresh CLI process, against the plain-read floor.
  find_package(liblzf REQUIRED)  # the benchmark writes the frame as binary_compressed too
  add_executable(frame_benchmark frame_benchmark.cpp)
  target_link_libraries(frame_benchmark PRIVATE footholds::pipeline footholds_scenes
                        nlohmann_json::nlohmann_json liblzf::liblzf)
  target_compile_definitions(frame_benchmark PRIVATE
    FOOTHOLDS_REAL_DATA="${PROJECT_SOURCE_DIR}/datasets/real"
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>")
  add_dependencies(frame_benchmark footholds)
  if(BUILD_TESTING)
    add_test(NAME benchmark.frame_smoke COMMAND frame_benchmark --quick)
  endif()
  add_executable(batch_benchmark batch_benchmark.cpp)
  target_link_libraries(batch_benchmark PRIVATE footholds::pipeline footholds_scenes)
  if(BUILD_TESTING)
    add_test(NAME benchmark.batch_smoke COMMAND batch_benchmark 2)
  endif()
endif()
