# 2D terrain: profile -> simplified polylines with a guaranteed tolerance. CGAL stays in
# this module's .cpp files.
find_package(CGAL REQUIRED)
footholds_library(terrain2d
  SOURCES simplify.cpp
  HEADERS profile.h simplify.h)
target_link_libraries(footholds_terrain2d PUBLIC footholds::capture PRIVATE CGAL::CGAL)

if(FOOTHOLDS_BUILD_BENCHMARKS)
  add_executable(simplify_benchmark simplify_benchmark.cpp)
  target_link_libraries(simplify_benchmark PRIVATE footholds::terrain2d benchmark::benchmark)
  if(BUILD_TESTING)
    add_test(NAME benchmark.simplify_smoke
             COMMAND simplify_benchmark --benchmark_min_time=0 --benchmark_filter=/100$)
  endif()
endif()
