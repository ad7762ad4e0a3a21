# libFuzzer targets (clang only): scripts/fuzz.sh configures and runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DEM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
foreach(target fuzz_scene fuzz_checkpoint)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dem_core dem_flags)
  # Linking with -fsanitize=fuzzer supplies main(); dem_flags already compiles everything with
  # the coverage instrumentation (fuzzer-no-link). Address and undefined make a memory error a
  # crash.
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
