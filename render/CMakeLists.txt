# dem_render: OSMesa context, sphere impostors, PNG, video. Reads core state, never writes it.
# dem_render_options: the option types and their parsing, without any GL, image or video
# library, so `dem` can check picture flags without loading the renderer (apps/render_plugin.hpp).
add_library(dem_render_options STATIC ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp)
target_include_directories(dem_render_options PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_render_options PUBLIC dem_core PRIVATE dem_flags)
set_target_properties(dem_render_options PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(NOT DEM_BUILD_RENDER)
  return()
endif()
file(GLOB DEM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DEM_RENDER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/options.cpp)
add_library(dem_render STATIC ${DEM_RENDER_SOURCES})
target_include_directories(dem_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_render PUBLIC dem_core dem_render_options PRIVATE dem_flags PkgConfig::OSMESA PkgConfig::LIBAV PNG::PNG OpenMP::OpenMP_CXX)
# Linked into the render plugin (a shared module) as well as into the tests.
set_target_properties(dem_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
