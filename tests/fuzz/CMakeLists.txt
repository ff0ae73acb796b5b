# libFuzzer harnesses (clang): configure a separate build with
#   CC=clang CXX=clang++ cmake -DFOOTHOLDS_BUILD_FUZZERS=ON ...   (tools/fuzz.sh does it)
# The whole build then carries -fsanitize=address,undefined,fuzzer-no-link.
foreach(h capture_problem config solver manifest)
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE footholds::pipeline)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
endforeach()
find_package(MPI COMPONENTS C)  # Debian's PCL config needs MPI found first
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
foreach(ext pcd ply)
  add_executable(fuzz_${ext} fuzz_loader.cpp)  # differential: PCL's readers as the reference
  target_compile_definitions(fuzz_${ext} PRIVATE FUZZ_EXTENSION=".${ext}" ${PCL_DEFINITIONS})
  target_include_directories(fuzz_${ext} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(fuzz_${ext} PRIVATE footholds::perception ${PCL_LIBRARIES})
  target_link_options(fuzz_${ext} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_edges fuzz_edges.cpp)
target_link_libraries(fuzz_edges PRIVATE footholds::perception)
target_link_options(fuzz_edges PRIVATE -fsanitize=fuzzer)
foreach(h mcap cdr)  # the ROS 2 recording reader and the CDR decoders
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE footholds::perception)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_rosbag2 fuzz_rosbag2.cpp)  # a .db3 (SQLite) and a recording's metadata.yaml
target_link_libraries(fuzz_rosbag2 PRIVATE footholds::perception)
target_compile_definitions(fuzz_rosbag2 PRIVATE FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
target_link_options(fuzz_rosbag2 PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_octomap fuzz_octomap.cpp)  # the .bt / .ot readers and the slice of a map
target_link_libraries(fuzz_octomap PRIVATE footholds::perception)
target_link_options(fuzz_octomap PRIVATE -fsanitize=fuzzer)
if(FOOTHOLDS_WITH_ROSBAG)  # a ROS 1 bag's PointCloud2 message
  add_executable(fuzz_ros1_cloud fuzz_ros1_cloud.cpp)
  target_compile_definitions(fuzz_ros1_cloud PRIVATE ${PCL_DEFINITIONS})
  target_include_directories(fuzz_ros1_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(fuzz_ros1_cloud PRIVATE footholds::perception)
  target_link_options(fuzz_ros1_cloud PRIVATE -fsanitize=fuzzer)
endif()
