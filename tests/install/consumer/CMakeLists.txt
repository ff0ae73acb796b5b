# An outside project using the footholds package, from an install prefix (CMAKE_PREFIX_PATH)
# or a build tree (footholds_DIR). C is not enabled here on purpose: the package's config
# must cope (PCL's needs MPI's C component).
cmake_minimum_required(VERSION 3.16)
project(footholds_consumer LANGUAGES CXX)
option(CONSUMER_UNKNOWN_COMPONENT "Ask for a component that does not exist (must fail)" OFF)
set(CONSUMER_ALL_HEADERS "" CACHE FILEPATH "A source that includes every installed header")
set(CONSUMER_STAIRS "" CACHE FILEPATH "datasets/real/ori_entrance_stairs_06.pcd")

if(CONSUMER_UNKNOWN_COMPONENT)
  find_package(footholds 0.1 REQUIRED COMPONENTS capture warp_drive)
  return()
endif()

# 1. The capture core alone: no third-party package is looked for.
find_package(footholds 0.1 REQUIRED COMPONENTS capture)
if(TARGET footholds::terrain2d OR TARGET footholds::pipeline OR DEFINED PCL_FOUND
   OR DEFINED CGAL_FOUND OR DEFINED OpenCV_FOUND)
  message(FATAL_ERROR "COMPONENTS capture loaded more than the capture core")
endif()
add_executable(capture_only capture_only.cpp)
target_link_libraries(capture_only PRIVATE footholds::capture)

# 2. Every component, each linked on its own to its own check, then all together.
find_package(footholds 0.1 REQUIRED COMPONENTS terrain2d perception pipeline)
foreach(t capture terrain2d perception pipeline)
  if(NOT TARGET footholds::${t} OR NOT footholds_${t}_FOUND)
    message(FATAL_ERROR "footholds::${t} missing")
  endif()
endforeach()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE footholds::capture footholds::terrain2d
                                       footholds::perception footholds::pipeline)
target_compile_definitions(consumer PRIVATE CONSUMER_STAIRS="${CONSUMER_STAIRS}")
if(CONSUMER_ALL_HEADERS)
  # Every installed header on its own includes only installed headers.
  add_library(all_headers OBJECT ${CONSUMER_ALL_HEADERS})
  target_link_libraries(all_headers PRIVATE footholds::pipeline)
endif()
