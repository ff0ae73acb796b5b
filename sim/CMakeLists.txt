# The physics-engine replay of capture steps (footholds verify): Debian's DART 6 (libdart-dev).
# Built only when DART is found; its headers stay in replay.cpp.
footholds_library(sim SOURCES replay.cpp HEADERS replay.h)
target_link_libraries(footholds_sim PUBLIC footholds::capture PRIVATE dart)

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# `footholds verify`: its inputs (foothold maps, capture problems), verify.json, verify.png.
add_library(footholds_verify STATIC verify.cpp filmstrip.cpp)
set_target_properties(footholds_verify PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_compile_features(footholds_verify PUBLIC cxx_std_17)
target_compile_options(footholds_verify PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
target_link_libraries(footholds_verify PUBLIC footholds::sim footholds::pipeline
                      PRIVATE footholds_report nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(footholds_verify SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
footholds_export(sim footholds_verify)

if(FOOTHOLDS_BUILD_BENCHMARKS)
  add_executable(verify_benchmark verify_benchmark.cpp)
  target_link_libraries(verify_benchmark PRIVATE footholds_verify benchmark::benchmark)
  target_compile_definitions(verify_benchmark PRIVATE
    FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  if(BUILD_TESTING)
    add_test(NAME benchmark.verify_smoke COMMAND verify_benchmark --benchmark_min_time=0)
  endif()
endif()
