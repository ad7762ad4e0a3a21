find_package(Catch2 2 REQUIRED)
include(Catch)
# Without the renderer (DEM_BUILD_RENDER=OFF) the tests of core alone: those of the renderer
# and of the programs draw.
file(GLOB DEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
if(DEM_BUILD_RENDER)
  file(GLOB DEM_DRAWING_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
  list(APPEND DEM_TEST_SOURCES ${DEM_DRAWING_TEST_SOURCES})
endif()
# ctest names each case by its TEST_CASE name, and CMake reads a ';' in it as a list separator:
# such a case is registered under the part before it, matches nothing and "passes" unrun.
foreach(source ${DEM_TEST_SOURCES})
  file(STRINGS ${source} bad REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad)
    message(FATAL_ERROR "${source}: a TEST_CASE name contains ';', which ctest would split and never run: ${bad}")
  endif()
endforeach()
add_executable(dem_tests main.cpp ${DEM_TEST_SOURCES})
target_link_libraries(dem_tests PRIVATE dem_core dem_flags Catch2::Catch2 fmt::fmt)
if(DEM_BUILD_RENDER)
  target_link_libraries(dem_tests PRIVATE dem_render)
endif()
target_include_directories(dem_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(dem_tests PRIVATE
  DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DEM_BINARY_DIR="${PROJECT_BINARY_DIR}"
  DEM_EXE="$<TARGET_FILE:dem>")
add_dependencies(dem_tests dem)
if(DEM_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(dem_tests PRIVATE DEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
catch_discover_tests(dem_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  PROPERTIES ENVIRONMENT "DISPLAY=")
