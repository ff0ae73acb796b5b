# libFuzzer harnesses (clang): configure a separate build with
#   CC=clang CXX=clang++ cmake -DFOOTHOLDS_BUILD_FUZZERS=ON ...   (tools/fuzz.sh does it)
# The whole build then carries -fsanitize=address,undefined,fuzzer-no-link.
foreach(h capture_problem config solver)
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE footholds::pipeline)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(ext pcd ply)
  add_executable(fuzz_${ext} fuzz_loader.cpp)
  target_compile_definitions(fuzz_${ext} PRIVATE FUZZ_EXTENSION=".${ext}")
  target_link_libraries(fuzz_${ext} PRIVATE footholds::perception)
  target_link_options(fuzz_${ext} PRIVATE -fsanitize=fuzzer)
endforeach()
