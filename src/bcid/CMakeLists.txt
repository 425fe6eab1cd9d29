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
            $<BUILD_INTERFACE:nanoflann::nanoflann>  # header-only: nothing to export
            ${CMAKE_DL_LIBS})  # linalg/blas_threads.cpp finds OpenBLAS's entry points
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

# Object libraries whose definitions take precedence over a shared library's for the
# executable that links them (so it must hold them, not a static library): bcid::NAME from
# linalg/NAME.cpp. Without CHOLMOD (neither libgomp's regions nor the BLAS are used) empty
# targets of the same names.
#  - serial_openmp: one-thread OpenMP regions inline (linalg/serial_openmp.hpp);
#  - parallel_blas: the factorisation's BLAS-3 calls in a fixed partition on bcid's threads
#    (linalg/parallel_blas.hpp).
function(bcid_interposer name)
    set(target bcid_${name})
    if(BCID_WITH_CHOLMOD)
        add_library(${target} OBJECT linalg/${name}.cpp)
        target_link_libraries(${target} PUBLIC bcid::bcid ${ARGN} ${CMAKE_DL_LIBS}
                              PRIVATE $<BUILD_INTERFACE:bcid::warnings>)
        set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    else()
        add_library(${target} INTERFACE)
    endif()
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
    add_library(bcid::${name} ALIAS ${target})
endfunction()
bcid_interposer(serial_openmp)
bcid_interposer(parallel_blas TBB::tbb)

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
