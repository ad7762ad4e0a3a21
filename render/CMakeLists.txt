# dem_render: OSMesa context, sphere impostors, PNG, video. Reads core state, never writes it.
file(GLOB DEM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dem_render STATIC ${DEM_RENDER_SOURCES})
target_include_directories(dem_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_render PUBLIC dem_core PRIVATE dem_flags PkgConfig::OSMESA PkgConfig::LIBAV PNG::PNG OpenMP::OpenMP_CXX)
