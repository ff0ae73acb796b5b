# Clouds (PCD, PLY) and OctoMaps to the push-plane height profile. PCL and OctoMap stay in
# this module's .cpp files; its headers expose plain types and opaque handles.
find_package(MPI COMPONENTS C)  # Debian's PCL config needs MPI found first
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters kdtree search sample_consensus segmentation)
find_package(octomap REQUIRED)
# PCD binary_compressed data is LZF (Debian's liblzf-dev); PCD is read here from the format's
# specification, not by libpcl_io, which would load VTK (docs/ARCHITECTURE.md, "Start-up").
find_package(liblzf REQUIRED)
# PLY through PCL's parser library alone (PCLConfig names only libpcl_io, which links it).
find_library(FOOTHOLDS_PCL_IO_PLY pcl_io_ply HINTS ${PCL_LIBRARY_DIRS})
if(NOT FOOTHOLDS_PCL_IO_PLY)
  message(FATAL_ERROR "libpcl_io_ply not found: install libpcl-dev")
endif()

# ROS 2 recordings: SQLite3 (.db3), MCAP chunks compressed with zstd or lz4 and checked with
# zlib's CRC-32, the folder's metadata.yaml (rosbag2.cpp).
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_library(FOOTHOLDS_ZSTD_LIB zstd)
find_library(FOOTHOLDS_LZ4_LIB lz4)
find_path(FOOTHOLDS_LZ4_INCLUDE lz4frame.h)
find_path(FOOTHOLDS_ZSTD_INCLUDE zstd.h)
if(NOT FOOTHOLDS_ZSTD_LIB OR NOT FOOTHOLDS_LZ4_LIB OR NOT FOOTHOLDS_LZ4_INCLUDE OR
   NOT FOOTHOLDS_ZSTD_INCLUDE)
  message(FATAL_ERROR "zstd or lz4 not found: install libzstd-dev liblz4-dev")
endif()

# The TF tree of a recording: Debian's tf2 BufferCore (libtf2-dev; with librostime and
# libconsole_bridge, no ROS runtime), for ROS 1 and ROS 2 recordings alike.
foreach(lib tf2 rostime console_bridge)
  find_library(FOOTHOLDS_TF_${lib} ${lib})
  if(NOT FOOTHOLDS_TF_${lib})
    message(FATAL_ERROR "lib${lib} not found: install libtf2-dev")
  endif()
  list(APPEND FOOTHOLDS_TF_LIBS ${FOOTHOLDS_TF_${lib}})
endforeach()
find_path(FOOTHOLDS_TF_INCLUDE tf2/buffer_core.h)
find_path(FOOTHOLDS_GEOMETRY_MSGS_INCLUDE geometry_msgs/TransformStamped.h)
if(NOT FOOTHOLDS_TF_INCLUDE OR NOT FOOTHOLDS_GEOMETRY_MSGS_INCLUDE)
  message(FATAL_ERROR "tf2 or geometry_msgs headers not found: install libtf2-dev")
endif()

# ROS 1 bags through Debian's rosbag_storage, sensor_msgs and pcl_conversions (optional).
option(FOOTHOLDS_WITH_ROSBAG "Read ROS 1 bags (needs Debian's librosbag-storage-dev)" ON)
set(FOOTHOLDS_BAG_SOURCES no_bag.cpp)
if(FOOTHOLDS_WITH_ROSBAG)
  # Found library by library: Debian's rosbag_storage.pc requires a pluginlib.pc that its
  # (ROS 2) pluginlib-dev does not ship, so pkg-config cannot resolve it.
  set(FOOTHOLDS_ROSBAG_LIBS "")
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common roslz4 console_bridge)
    find_library(FOOTHOLDS_LIB_${lib} ${lib})
    if(NOT FOOTHOLDS_LIB_${lib})
      message(FATAL_ERROR "lib${lib} not found: install librosbag-storage-dev (or configure "
                          "with -DFOOTHOLDS_WITH_ROSBAG=OFF)")
    endif()
    list(APPEND FOOTHOLDS_ROSBAG_LIBS ${FOOTHOLDS_LIB_${lib}})
  endforeach()
  find_path(FOOTHOLDS_ROSBAG_INCLUDE rosbag/bag.h)
  find_path(FOOTHOLDS_PCL_CONVERSIONS_INCLUDE pcl_conversions/pcl_conversions.h)
  # rosbag/bag.h includes pluginlib and class_loader, which Debian installs ROS 2 style.
  set(FOOTHOLDS_ROSBAG_EXTRA_INCLUDES "")
  foreach(pair "pluginlib/class_loader.hpp|pluginlib" "class_loader/class_loader.hpp|class_loader"
               "rcutils/logging_macros.h|rcutils" "rcpputils/filesystem_helper.hpp|rcpputils"
               "ament_index_cpp/get_package_prefix.hpp|ament_index_cpp")
    string(REPLACE "|" ";" parts "${pair}")
    list(GET parts 0 header)
    list(GET parts 1 suffix)
    find_path(FOOTHOLDS_INC_${suffix} ${header} PATH_SUFFIXES ${suffix})
    if(FOOTHOLDS_INC_${suffix})
      list(APPEND FOOTHOLDS_ROSBAG_EXTRA_INCLUDES ${FOOTHOLDS_INC_${suffix}})
    endif()
  endforeach()
  if(NOT FOOTHOLDS_ROSBAG_INCLUDE OR NOT FOOTHOLDS_PCL_CONVERSIONS_INCLUDE)
    message(FATAL_ERROR "rosbag or pcl_conversions headers not found: install "
                        "librosbag-storage-dev libsensor-msgs-dev libpcl-conversions-dev")
  endif()
  set(FOOTHOLDS_BAG_SOURCES bag.cpp)
  # The same library without bags, for the cloud module of non-bag inputs (tools/).
  add_library(footholds_perception_no_bag OBJECT no_bag.cpp)
  target_compile_features(footholds_perception_no_bag PRIVATE cxx_std_17)
  set_target_properties(footholds_perception_no_bag PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                               CXX_VISIBILITY_PRESET hidden)
  target_include_directories(footholds_perception_no_bag SYSTEM PRIVATE ${PROJECT_SOURCE_DIR}
    ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
  # One target with the ROS libraries and headers, for perception and the tests' bag writer.
  add_library(footholds_rosbag_deps INTERFACE)
  target_link_libraries(footholds_rosbag_deps INTERFACE ${FOOTHOLDS_ROSBAG_LIBS})
  target_include_directories(footholds_rosbag_deps SYSTEM INTERFACE
    $<BUILD_INTERFACE:${FOOTHOLDS_ROSBAG_INCLUDE}>
    $<BUILD_INTERFACE:${FOOTHOLDS_PCL_CONVERSIONS_INCLUDE}>)
  foreach(dir ${FOOTHOLDS_ROSBAG_EXTRA_INCLUDES})
    target_include_directories(footholds_rosbag_deps SYSTEM INTERFACE $<BUILD_INTERFACE:${dir}>)
  endforeach()
  footholds_export(perception footholds_rosbag_deps)
endif()

footholds_library(perception
  SOURCES atomic_file.cpp bridge.cpp edges.cpp frames.cpp options.cpp pcd_write.cpp perception.cpp
          point_cloud.cpp io/pcd.cpp io/ply.cpp io/octomap_file.cpp io/source.cpp push_plane.cpp
          mcap_writer.cpp recording_state.cpp ros2_bag.cpp ros2_msgs.cpp rosbag2.cpp
          stages.cpp surfaces.cpp
          ${FOOTHOLDS_BAG_SOURCES}
  HEADERS bridge.h frames.h options.h perception.h point_cloud.h push_plane.h recording_state.h ros2_msgs.h
          rosbag2.h stages.h surfaces.h)
target_link_libraries(footholds_perception
  PUBLIC footholds::capture footholds::terrain2d
  PRIVATE ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES} liblzf::liblzf
          ${FOOTHOLDS_PCL_IO_PLY} SQLite::SQLite3 ZLIB::ZLIB yaml-cpp ${FOOTHOLDS_ZSTD_LIB}
          ${FOOTHOLDS_LZ4_LIB} ${FOOTHOLDS_TF_LIBS})
target_include_directories(footholds_perception SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS} ${FOOTHOLDS_LZ4_INCLUDE} ${FOOTHOLDS_ZSTD_INCLUDE}
  ${FOOTHOLDS_TF_INCLUDE} ${FOOTHOLDS_GEOMETRY_MSGS_INCLUDE})
# OCTOMAP_NODEBUGOUT: OctoMap's templates instantiated here print their debug lines
# (fprintf to stderr) unless it is defined.
target_compile_definitions(footholds_perception PRIVATE ${PCL_DEFINITIONS} OCTOMAP_NODEBUGOUT
                                                     PCL_NO_PRECOMPILE)
if(NOT BUILD_SHARED_LIBS)
  # ... and hidden visibility makes the calls bind to those quiet copies, not to Debian's
  # liboctomap ones (which print) when the code lands in a shared module (footholds-cloud.so).
  set_target_properties(footholds_perception PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                        VISIBILITY_INLINES_HIDDEN ON)
endif()
if(FOOTHOLDS_WITH_ROSBAG)
  target_link_libraries(footholds_perception PRIVATE footholds_rosbag_deps)
  target_compile_definitions(footholds_perception PRIVATE FOOTHOLDS_WITH_ROSBAG)
endif()

if(FOOTHOLDS_BUILD_BENCHMARKS)
  set(FOOTHOLDS_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/datasets/real")  # in the repository
  add_executable(perception_benchmark perception_benchmark.cpp)
  target_link_libraries(perception_benchmark PRIVATE footholds::perception footholds_scenes)
  target_compile_definitions(perception_benchmark PRIVATE
    FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA_DIR}"
    FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  if(BUILD_TESTING)
    add_test(NAME benchmark.perception_smoke COMMAND perception_benchmark --quick)
  endif()
endif()
