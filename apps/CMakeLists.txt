# dem: the command line. The renderer is a plugin (libdem_render.so, written beside dem) that
# dem loads only when a command draws, so runs without pictures and the benchmarks do not map
# OSMesa, libLLVM, libpng or FFmpeg (apps/render_plugin.hpp).
add_executable(dem main.cpp cmd_run.cpp cmd_bench.cpp cmd_render.cpp cmd_accuracy.cpp cmd_report.cpp cmd_sweep.cpp cmd_bench_demos.cpp child_process.cpp gnuplot.cpp
  run_loop.cpp frame_options.cpp render_link.cpp process_comm.cpp)
target_include_directories(dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem PRIVATE dem_core dem_render_options dem_flags CLI11::CLI11 fmt::fmt ${CMAKE_DL_LIBS})

if(DEM_BUILD_RENDER)
  add_library(dem_render_plugin MODULE render_plugin.cpp frame_hooks.cpp frame_options.cpp run_loop.cpp)
  target_include_directories(dem_render_plugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dem_render_plugin PRIVATE dem_render dem_core dem_flags CLI11::CLI11 fmt::fmt)
  set_target_properties(dem_render_plugin PROPERTIES OUTPUT_NAME dem_render PREFIX "lib" CXX_VISIBILITY_PRESET hidden
                                                     LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # Every symbol resolved at link time (a module may otherwise leave some to fail at dlopen).
  target_link_options(dem_render_plugin PRIVATE -Wl,--no-undefined)
  add_dependencies(dem dem_render_plugin)
else()
  target_compile_definitions(dem PRIVATE DEM_NO_RENDER=1)
endif()

# Bench-only driver (no render libraries) for measuring thread scaling on other machines.
add_executable(dem-bench bench_main.cpp cmd_bench.cpp run_loop.cpp process_comm.cpp)
target_include_directories(dem-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem-bench PRIVATE dem_core dem_flags CLI11::CLI11 fmt::fmt)
if(DEM_HAVE_MPI)
  target_link_libraries(dem PRIVATE dem_mpi)
  target_link_libraries(dem-bench PRIVATE dem_mpi)
endif()
