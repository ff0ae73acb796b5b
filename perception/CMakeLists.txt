# Clouds (PCD, PLY) and OctoMaps to the push-plane height profile. PCL and OctoMap stay in
# this module's .cpp files; its headers expose plain types and opaque handles.
find_package(MPI COMPONENTS C)  # Debian's PCL config needs MPI found first
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters kdtree search)
find_package(octomap REQUIRED)

footholds_library(perception
  SOURCES atomic_file.cpp options.cpp perception.cpp point_cloud.cpp push_plane.cpp stages.cpp
  HEADERS atomic_file.h options.h perception.h point_cloud.h push_plane.h stages.h)
target_link_libraries(footholds_perception
  PUBLIC footholds::capture footholds::terrain2d
  PRIVATE ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(footholds_perception SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(footholds_perception PRIVATE ${PCL_DEFINITIONS})

if(FOOTHOLDS_BUILD_BENCHMARKS)
  get_filename_component(FOOTHOLDS_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/datasets/real"
                         ABSOLUTE)
  add_executable(perception_benchmark perception_benchmark.cpp)
  target_link_libraries(perception_benchmark PRIVATE footholds::perception footholds_scenes)
  target_compile_definitions(perception_benchmark PRIVATE
    FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA_DIR}")
  if(BUILD_TESTING)
    add_test(NAME benchmark.perception_smoke COMMAND perception_benchmark --quick)
  endif()
endif()
