# Configuration, the end-to-end run, file formats (JSON), reports, batch runs.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)  # the images' encoder (libpng: no imgcodecs at run time)

# footholds_pipeline_part(TARGET SOURCES...): a static library inside the pipeline component.
function(footholds_pipeline_part target)
  add_library(${target} STATIC ${ARGN})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  footholds_export(pipeline ${target})
endfunction()

# PNG encoding (libpng, the image data compressed by libdeflate), for the images and the
# atlas's raster layers.
find_library(FOOTHOLDS_DEFLATE_LIB deflate)
find_path(FOOTHOLDS_DEFLATE_INCLUDE libdeflate.h)
if(NOT FOOTHOLDS_DEFLATE_LIB OR NOT FOOTHOLDS_DEFLATE_INCLUDE)
  message(FATAL_ERROR "libdeflate not found: install libdeflate-dev")
endif()
footholds_pipeline_part(footholds_png png.cpp)
target_link_libraries(footholds_png PUBLIC footholds::perception footholds::capture PNG::PNG
                      PRIVATE ${FOOTHOLDS_DEFLATE_LIB})
target_include_directories(footholds_png SYSTEM PRIVATE ${FOOTHOLDS_DEFLATE_INCLUDE})

# The image renderers (OpenCV): linked into programs that link the pipeline library, loaded
# on demand by the CLI's cloud module from footholds-report.so (report_backend.h).
footholds_pipeline_part(footholds_report report.cpp plot.cpp)
target_link_libraries(footholds_report PUBLIC footholds::perception footholds::capture
                      PRIVATE footholds_png ${OpenCV_LIBS})
target_include_directories(footholds_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

footholds_library(pipeline
  SOURCES atlas.cpp atlas_page.cpp batch.cpp capture_io.cpp config.cpp files.cpp json_util.cpp mcap_output.cpp
          perception_json.cpp profile_io.cpp report_dispatch.cpp ros2_out.cpp run.cpp terrain_io.cpp
  HEADERS atlas.h batch.h capture_io.h config.h profile_io.h report.h run.h terrain_io.h)
target_link_libraries(footholds_pipeline
  PUBLIC footholds::capture footholds::terrain2d footholds::perception footholds_report
         footholds_png
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
find_package(Threads REQUIRED)
target_link_libraries(footholds_pipeline PRIVATE Threads::Threads)
# --mcap: the ROS 2 messages serialized by Debian's Fast CDR (ros2_out.cpp).
find_package(fastcdr REQUIRED)
target_link_libraries(footholds_pipeline PRIVATE fastcdr)
set_source_files_properties(mcap_output.cpp PROPERTIES
  COMPILE_DEFINITIONS FOOTHOLDS_VERSION="${PROJECT_VERSION}")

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
  # Benchmarks that also run the CLI (each a fresh process) beside the library.
  function(footholds_cli_benchmark name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE footholds::pipeline footholds_scenes ${ARGN})
    target_compile_definitions(${name} PRIVATE
      FOOTHOLDS_REAL_DATA="${PROJECT_SOURCE_DIR}/datasets/real"
      FOOTHOLDS_CLI="$<TARGET_FILE:footholds>")
    add_dependencies(${name} footholds)
    if(BUILD_TESTING)
      string(REPLACE "_benchmark" "" short ${name})
      add_test(NAME benchmark.${short}_smoke COMMAND ${name} --quick)
    endif()
  endfunction()
  footholds_cli_benchmark(atlas_benchmark)
  # What --mcap adds to a run over the bundled ROS 2 walk.
  footholds_cli_benchmark(mcap_benchmark)
  # A frame to footholds on one core, each run a fresh CLI process, against the plain-read floor
  # (it writes the frame as binary_compressed too: liblzf).
  find_package(liblzf REQUIRED)
  footholds_cli_benchmark(frame_benchmark nlohmann_json::nlohmann_json liblzf::liblzf)
  # ... and against the floor of any reader that touches every point: a minimal C process's
  # one pass over a mapping of the file.
  add_executable(mmap_pass mmap_pass.c)
  target_compile_definitions(frame_benchmark PRIVATE FOOTHOLDS_MMAP_PASS="$<TARGET_FILE:mmap_pass>")
  add_dependencies(frame_benchmark mmap_pass)
  add_executable(batch_benchmark batch_benchmark.cpp)
  target_link_libraries(batch_benchmark PRIVATE footholds::pipeline footholds_scenes)
  if(BUILD_TESTING)
    add_test(NAME benchmark.batch_smoke COMMAND batch_benchmark 2)
  endif()
endif()
