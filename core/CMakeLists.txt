# dem_core: particles, spatial hash, contact laws, geometry, integration, scenes, I/O.
# No GL, image or video code.
file(GLOB_RECURSE DEM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dem_core STATIC ${DEM_CORE_SOURCES})
target_include_directories(dem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_core
  PUBLIC Eigen3::Eigen xsimd OpenMP::OpenMP_CXX dem_flags
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
# Position-independent: also linked into the render plugin (apps/render_plugin.hpp).
set_target_properties(dem_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
