# Unit tests per module (mirroring the source folders), CLI integration tests, and a test
# that an outside project can find_package(footholds) after install.

# The capture core's suites link the core alone: it must stand without third-party libraries.
add_executable(capture_tests
  capture/path_test.cpp
  capture/polynomial_test.cpp
  capture/lip_test.cpp
  capture/exact_test.cpp
  capture/shooting_test.cpp
  capture/feasibility_test.cpp
  capture/enumerate_test.cpp
  capture/swing_test.cpp
  capture/steps_test.cpp
  capture/grid_test.cpp
  capture/property_test.cpp
  capture/robustness_test.cpp)
target_link_libraries(capture_tests PRIVATE footholds::capture GTest::gtest_main)
target_include_directories(capture_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(capture_tests DISCOVERY_TIMEOUT 60)

# Replaces the global operator new to count allocations: its own executable.
add_executable(capture_no_alloc_test capture/no_alloc_test.cpp)
target_link_libraries(capture_no_alloc_test PRIVATE footholds::capture GTest::gtest_main)
gtest_discover_tests(capture_no_alloc_test DISCOVERY_TIMEOUT 60)

if(NOT FOOTHOLDS_CAPTURE_ONLY)
  # Real recorded clouds, in the repository (datasets/real, provenance in its README).
  set(FOOTHOLDS_REAL_DATA "${PROJECT_SOURCE_DIR}/datasets/real")
  foreach(f ori_entrance_stairs_06.pcd drc_tilted_steps.pcd drc_cinder_blocks_close.pcd
            quadruped_grid_stairs.pcd kinect_stairs_0000.pcd kinect_stairs_0001.pcd
            freiburg_geb079.bt)
    if(NOT EXISTS "${FOOTHOLDS_REAL_DATA}/${f}")
      message(FATAL_ERROR "datasets/real/${f} is missing: the tests need it (see datasets/README.md)")
    endif()
  endforeach()
  add_executable(perception_tests
    perception/loader_test.cpp
    perception/reader_equivalence_test.cpp
    perception/in_place_test.cpp
    perception/synthetic_test.cpp
    perception/real_data_test.cpp
    perception/surfaces_test.cpp
    perception/bridge_test.cpp)
  # PCL's own readers (libpcl_io) are the reference of reader_equivalence_test.cpp.
  find_package(MPI COMPONENTS C)  # Debian's PCL config needs MPI found first
  find_package(PCL 1.10 REQUIRED COMPONENTS common io)
  target_link_libraries(perception_tests PRIVATE footholds::perception footholds_scenes
                                                 GTest::gtest_main ${PCL_LIBRARIES})
  target_include_directories(perception_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(perception_tests PRIVATE ${PCL_DEFINITIONS})
  target_compile_definitions(perception_tests PRIVATE
    FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA}")
  gtest_discover_tests(perception_tests DISCOVERY_TIMEOUT 60)
  # The same readers on files read into memory, as when a file cannot be mapped: the same
  # points and the same errors.
  add_test(NAME perception.loaders_without_mapping
    COMMAND perception_tests --gtest_filter=Loader*:ReaderEquivalence*:WrittenByPcl*)
  set_tests_properties(perception.loaders_without_mapping PROPERTIES
    ENVIRONMENT FOOTHOLDS_NO_MMAP=1)

  add_executable(terrain2d_tests terrain2d/simplify_test.cpp)
  target_link_libraries(terrain2d_tests PRIVATE footholds::terrain2d GTest::gtest_main)
  gtest_discover_tests(terrain2d_tests DISCOVERY_TIMEOUT 60)

  add_executable(pipeline_tests pipeline/capture_io_test.cpp pipeline/config_test.cpp
                                pipeline/files_test.cpp)
  target_link_libraries(pipeline_tests PRIVATE footholds::pipeline GTest::gtest_main
    nlohmann_json::nlohmann_json)
  target_compile_definitions(pipeline_tests PRIVATE
    FOOTHOLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(pipeline_tests DISCOVERY_TIMEOUT 60)

  # The capture atlas on synthetic height fields: closed forms, symmetries, equality with runs.
  add_executable(atlas_tests pipeline/atlas_test.cpp pipeline/atlas_page_test.cpp)
  target_link_libraries(atlas_tests PRIVATE footholds::pipeline GTest::gtest_main)
  gtest_discover_tests(atlas_tests DISCOVERY_TIMEOUT 60)

  # Perception, terrain and capture together on synthetic frames with exact profiles.
  add_executable(terrain_accuracy_tests pipeline/terrain_accuracy_test.cpp)
  target_link_libraries(terrain_accuracy_tests PRIVATE footholds::pipeline footholds_scenes
                                                       GTest::gtest_main)
  target_compile_definitions(terrain_accuracy_tests PRIVATE
    FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  gtest_discover_tests(terrain_accuracy_tests DISCOVERY_TIMEOUT 60)

  # Ground between a spinning lidar's rings: bridged where the rays bound it, never a hole.
  add_executable(lidar_ground_tests pipeline/lidar_ground_test.cpp)
  target_link_libraries(lidar_ground_tests PRIVATE footholds::pipeline footholds_scenes
                                                   GTest::gtest_main)
  gtest_discover_tests(lidar_ground_tests DISCOVERY_TIMEOUT 60)

  # What each command loads is a property of the module build (FOOTHOLDS_CLOUD_MODULE=ON, the
  # default); the sanitizer build links the cloud commands into the binary instead.
  if(FOOTHOLDS_CLOUD_MODULE)
    add_executable(cli_tests tools/cli_test.cpp tools/startup_test.cpp)
  else()
    add_executable(cli_tests tools/cli_test.cpp)
  endif()
  target_link_libraries(cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_tests PRIVATE
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>"
    FOOTHOLDS_SCENE="$<TARGET_FILE:footholds-scene>"
    FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA}"
    FOOTHOLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(cli_tests footholds footholds-scene)
  gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)

  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  add_executable(run_tests tools/run_test.cpp tools/batch_test.cpp tools/bad_input_test.cpp
                           tools/atlas_cli_test.cpp tools/atlas_page_cli_test.cpp
                           tools/frames_test.cpp tools/outputs_test.cpp)
  target_link_libraries(run_tests PRIVATE footholds::perception GTest::gtest_main
                                          nlohmann_json::nlohmann_json ${OpenCV_LIBS})
  target_include_directories(run_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(run_tests PRIVATE
    FOOTHOLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>"
    FOOTHOLDS_SCENE="$<TARGET_FILE:footholds-scene>"
    FOOTHOLDS_REAL_DATA="${FOOTHOLDS_REAL_DATA}")
  add_dependencies(run_tests footholds footholds-scene)
  gtest_discover_tests(run_tests DISCOVERY_TIMEOUT 60)

  # atlas.html in a real browser: Debian's chromium driven by puppeteer-core (tests/browser,
  # installed there by `npm ci` from tools/setup.sh). Skipped (exit 77) without node, chromium
  # or the installed package.
  find_program(FOOTHOLDS_NODE_PROGRAM node)
  if(FOOTHOLDS_NODE_PROGRAM)
    add_test(NAME browser.atlas_page
             COMMAND ${FOOTHOLDS_NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/browser/atlas_page_test.js
                     $<TARGET_FILE:footholds> ${FOOTHOLDS_REAL_DATA})
  else()
    add_test(NAME browser.atlas_page
             COMMAND sh -c "echo 'browser.atlas_page: skipped, no node'; exit 77")
  endif()
  set_tests_properties(browser.atlas_page PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)

  # ROS 2 recordings written by independent implementations (datasets/ros2).
  add_executable(ros2_tests tools/ros2_test.cpp)
  find_package(SQLite3 REQUIRED)  # the WAL-mode recording the test makes
  target_link_libraries(ros2_tests PRIVATE footholds::perception GTest::gtest_main
                                           nlohmann_json::nlohmann_json SQLite::SQLite3)
  target_compile_definitions(ros2_tests PRIVATE
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>"
    FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  add_dependencies(ros2_tests footholds)
  gtest_discover_tests(ros2_tests DISCOVERY_TIMEOUT 60)

  # The MCAP output (--mcap) read back by independent implementations with Node
  # (tests/mcap/check_mcap.js; skipped, exit 77, without node or its pinned packages).
  add_executable(mcap_grid_fixture mcap/grid_fixture.cpp)
  target_link_libraries(mcap_grid_fixture PRIVATE footholds::pipeline)
  add_test(NAME mcap.read_back_independently
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_checks.sh $<TARGET_FILE:footholds>
                   $<TARGET_FILE:mcap_grid_fixture> ${PROJECT_SOURCE_DIR}/datasets)
  set_tests_properties(mcap.read_back_independently PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  add_dependencies(mcap_grid_fixture footholds)

  # The Python module against the CLI (pytest, Debian's python3).
  if(FOOTHOLDS_WITH_PYTHON)
    add_test(NAME python.pytest
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
              ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.pytest PROPERTIES ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:footholds_python>;FOOTHOLDS_CLI=$<TARGET_FILE:footholds>;FOOTHOLDS_DATASETS=${PROJECT_SOURCE_DIR}/datasets")
  endif()

  # A recorded walk with the robot's own state (TF, odometry): ROS 2, and ROS 1 when bags build.
  add_executable(walk_tests tools/walk_test.cpp)
  target_link_libraries(walk_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(walk_tests PRIVATE
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>"
    FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  add_dependencies(walk_tests footholds)
  gtest_discover_tests(walk_tests DISCOVERY_TIMEOUT 60)

  if(FOOTHOLDS_WITH_ROSBAG)
    # Real ROS bags, written with the rosbag C++ API from the synthetic scenes.
    add_executable(write_test_bag tools/write_test_bag.cpp)
    target_link_libraries(write_test_bag PRIVATE footholds_rosbag_deps footholds::perception
                                                 ${PCL_LIBRARIES})
    target_include_directories(write_test_bag SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    add_executable(bag_tests tools/bag_test.cpp)
    target_link_libraries(bag_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(bag_tests PRIVATE
      FOOTHOLDS_CLI="$<TARGET_FILE:footholds>"
      FOOTHOLDS_SCENE="$<TARGET_FILE:footholds-scene>"
      FOOTHOLDS_WRITE_BAG="$<TARGET_FILE:write_test_bag>")
    add_dependencies(bag_tests footholds footholds-scene write_test_bag)
    target_compile_definitions(walk_tests PRIVATE FOOTHOLDS_WRITE_BAG="$<TARGET_FILE:write_test_bag>")
    add_dependencies(walk_tests write_test_bag)
    gtest_discover_tests(bag_tests DISCOVERY_TIMEOUT 60)
  endif()

  # The package from an install prefix and from the build tree: a consumer links every
  # component and runs the pipeline on the bundled stairs (tests/install/check_install.cmake).
  add_test(NAME install.find_package_footholds
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
      -DGENERATOR=${CMAKE_GENERATOR}
      -DSTAIRS=${PROJECT_SOURCE_DIR}/datasets/real/ori_entrance_stairs_06.pcd
      "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
      "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DC_COMPILER=${CMAKE_C_COMPILER}
      "-DPYTHON=$<$<BOOL:${FOOTHOLDS_WITH_PYTHON}>:${Python3_EXECUTABLE}>"
      "-DPYTHON_DIR=${FOOTHOLDS_PYTHON_INSTALL_DIR}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
  set_tests_properties(install.find_package_footholds PROPERTIES TIMEOUT 300)
endif()

# The README's Slurm array on a single-node Slurm cluster started by the test, then
# `footholds batch --merge` (skipped, exit 77, without slurm-wlm and munge or root).
if(FOOTHOLDS_CLOUD_MODULE)
  add_test(NAME slurm.array_shards_merge
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh
                   $<TARGET_FILE:footholds> ${PROJECT_SOURCE_DIR}/datasets/real)
  set_tests_properties(slurm.array_shards_merge PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77)
endif()

# A clone stands on its own: no tracked file names a path outside the repository.
add_test(NAME repo.no_outside_paths
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/no_outside_paths.sh ${PROJECT_SOURCE_DIR})
# ... and a clone of the committed tree, alone in an empty folder, configures with its tests.
add_test(NAME repo.fresh_clone_configures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/fresh_clone.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(repo.fresh_clone_configures PROPERTIES TIMEOUT 300)

# Footholds replayed in the physics engine (DART): built when DART was found.
if(TARGET footholds_verify)
  add_executable(sim_tests sim/replay_test.cpp)
  target_link_libraries(sim_tests PRIVATE footholds_verify GTest::gtest_main
                                          nlohmann_json::nlohmann_json)
  target_compile_definitions(sim_tests PRIVATE FOOTHOLDS_DATASETS="${PROJECT_SOURCE_DIR}/datasets")
  gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  add_executable(verify_cli_tests tools/verify_cli_test.cpp)
  target_link_libraries(verify_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                                                 ${OpenCV_LIBS})
  target_include_directories(verify_cli_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(verify_cli_tests PRIVATE
    FOOTHOLDS_CLI="$<TARGET_FILE:footholds>" FOOTHOLDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(verify_cli_tests footholds)
  gtest_discover_tests(verify_cli_tests DISCOVERY_TIMEOUT 60)
endif()
