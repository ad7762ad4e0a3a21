add_executable(dem main.cpp cmd_run.cpp cmd_bench.cpp cmd_render.cpp run_loop.cpp frame_hooks.cpp)
target_include_directories(dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem PRIVATE dem_core dem_render dem_flags CLI11::CLI11 fmt::fmt)

# Bench-only driver (no render libraries) for measuring thread scaling on other machines.
add_executable(dem-bench bench_main.cpp cmd_bench.cpp run_loop.cpp)
target_include_directories(dem-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem-bench PRIVATE dem_core dem_flags CLI11::CLI11 fmt::fmt)
