# dem_core: particles, spatial hash, contact laws, geometry, integration, scenes, I/O.
# No GL, image or video code.
file(GLOB_RECURSE DEM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The MPI communicator is a library of its own (dem_mpi, below): core/ needs no MPI to build.
list(FILTER DEM_CORE_SOURCES EXCLUDE REGEX "/parallel/mpi_comm\\.cpp$")
add_library(dem_core STATIC ${DEM_CORE_SOURCES})
target_include_directories(dem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_core
  PUBLIC Eigen3::Eigen xsimd OpenMP::OpenMP_CXX dem_flags
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
# Position-independent: also linked into the render plugin (apps/render_plugin.hpp).
set_target_properties(dem_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# dem_mpi: core/parallel/comm.hpp over MPI_COMM_WORLD, where OpenMPI is found (DEM_MPI).
if(DEM_HAVE_MPI)
  add_library(dem_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpi_comm.cpp)
  target_link_libraries(dem_mpi PUBLIC dem_core MPI::MPI_CXX PRIVATE fmt::fmt)
  target_compile_definitions(dem_mpi PUBLIC DEM_HAVE_MPI=1)
  set_target_properties(dem_mpi PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
