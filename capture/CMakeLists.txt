# The capture-point core: C++ standard library only (no I/O, no third-party dependency).
footholds_library(capture
  SOURCES enumerate.cpp exact.cpp feasibility.cpp polynomial.cpp shooting.cpp steps.cpp
          swing.cpp terrain_index.cpp
  HEADERS enumerate.h error.h exact.h feasibility.h lip.h path.h polynomial.h shooting.h
          steps.h swing.h terrain_index.h types.h)
target_link_libraries(footholds_capture PUBLIC footholds::common)

# Benchmarks live next to the code they measure; each also runs once as a smoke test.
if(FOOTHOLDS_BUILD_BENCHMARKS)
  add_executable(capture_benchmark capture_benchmark.cpp)
  target_link_libraries(capture_benchmark PRIVATE footholds::capture benchmark::benchmark)
  if(BUILD_TESTING)
    add_test(NAME benchmark.capture_smoke
             COMMAND capture_benchmark --benchmark_min_time=0 --benchmark_filter=Fig9|Stairs)
  endif()
endif()
