# Clouds (PCD, PLY) and OctoMaps to the push-plane height profile. PCL and OctoMap stay in
# this module's .cpp files; its headers expose plain types and opaque handles.
find_package(MPI COMPONENTS C)  # Debian's PCL config needs MPI found first
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters kdtree search)
find_package(octomap REQUIRED)

footholds_library(perception
  SOURCES options.cpp perception.cpp point_cloud.cpp push_plane.cpp stages.cpp
  HEADERS options.h perception.h point_cloud.h push_plane.h stages.h)
target_link_libraries(footholds_perception
  PUBLIC footholds::capture footholds::terrain2d
  PRIVATE ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(footholds_perception SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(footholds_perception PRIVATE ${PCL_DEFINITIONS})
