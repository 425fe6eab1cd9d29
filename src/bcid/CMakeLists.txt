# The core library: everything in src/bcid except imaging.
find_package(fmt REQUIRED)

add_library(bcid)
add_library(bcid::bcid ALIAS bcid)
list(TRANSFORM BCID_VTK_COMPONENTS PREPEND VTK:: OUTPUT_VARIABLE _bcid_vtk_targets)
target_compile_features(bcid PUBLIC cxx_std_20)
set_target_properties(bcid PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(bcid PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bcid
    PUBLIC Eigen3::Eigen fmt::fmt
    PRIVATE $<BUILD_INTERFACE:bcid::warnings> TBB::tbb ${_bcid_vtk_targets} ZLIB::ZLIB
            $<BUILD_INTERFACE:nanoflann::nanoflann>)  # header-only: nothing to export
if(BCID_PRECOMPILED_HEADERS)
    target_precompile_headers(bcid PRIVATE <Eigen/Core> <Eigen/Sparse> <fmt/format.h> <vector>
                              <string> <algorithm>)
endif()
if(BCID_WITH_CHOLMOD)
    target_include_directories(bcid PRIVATE ${CHOLMOD_INCLUDE_DIR})
    target_link_libraries(bcid PRIVATE ${CHOLMOD_LIBRARY} LAPACK::LAPACK)
endif()
if(BCID_WITH_GMSH)
    # Not libgmsh itself: the module bcid_gmsh (mesh/io) links it and bcid dlopens the module.
    target_link_libraries(bcid PRIVATE ${CMAKE_DL_LIBS})
endif()

# One-thread OpenMP regions inline (linalg/serial_openmp.hpp): an object library, so that an
# executable that links it holds the definition its shared libraries bind to. Without CHOLMOD
# (nothing in bcid opens OpenMP regions) an empty target of the same name.
if(BCID_WITH_CHOLMOD)
    add_library(bcid_serial_openmp OBJECT linalg/serial_openmp.cpp)
    target_link_libraries(bcid_serial_openmp PUBLIC bcid::bcid ${CMAKE_DL_LIBS} PRIVATE $<BUILD_INTERFACE:bcid::warnings>)
    set_target_properties(bcid_serial_openmp PROPERTIES POSITION_INDEPENDENT_CODE ON)
else()
    add_library(bcid_serial_openmp INTERFACE)
endif()
set_target_properties(bcid_serial_openmp PROPERTIES EXPORT_NAME serial_openmp)
add_library(bcid::serial_openmp ALIAS bcid_serial_openmp)

add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(linalg)
add_subdirectory(geometry)
add_subdirectory(fem)
add_subdirectory(constraints)
add_subdirectory(solver)
add_subdirectory(simulation)
add_subdirectory(registration)
add_subdirectory(metrics)
add_subdirectory(configurations)

if(BCID_WITH_IMAGING)
    add_subdirectory(imaging)
endif()
