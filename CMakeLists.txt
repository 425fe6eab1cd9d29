cmake_minimum_required(VERSION 3.20)
project(bcid VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Model-based identification of anatomical boundary conditions")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
    set(BCID_TOP_LEVEL ON)
else()
    set(BCID_TOP_LEVEL OFF)
endif()

option(BCID_BUILD_TESTS "Build the GoogleTest suite" ${BCID_TOP_LEVEL})
option(BCID_BUILD_APP "Build the bcid command-line tool" ON)
option(BCID_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(BCID_BUILD_EXAMPLES "Build the examples" OFF)
option(BCID_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(BCID_SANITIZE "Build with address and undefined-behaviour sanitisers" OFF)
# Copyleft back-ends (see README, section Licences).
option(BCID_WITH_CHOLMOD "Sparse Cholesky by CHOLMOD (SuiteSparse; supernodal module is GPL)" ON)
option(BCID_WITH_GMSH "Read and write Gmsh .msh files through the Gmsh SDK (GPL)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(bcid_warnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore IOXML IOLegacy IOGeometry IOPLY IOImage)
find_package(TBB REQUIRED)
# Header-only k-d tree (BSD) behind geometry::PointTree; used privately, not needed downstream.
find_package(nanoflann REQUIRED)
if(BCID_WITH_CHOLMOD)
    find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
    find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
    find_package(LAPACK REQUIRED)
endif()
if(BCID_WITH_GMSH)
    find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
    find_library(GMSH_LIBRARY gmsh REQUIRED)
endif()
# Only the module bcid_gmsh links Gmsh; bcid loads it on first .msh use (src/bcid/mesh/io).
include(GNUInstallDirs)
set(BCID_GMSH_MODULE_FILE ${CMAKE_SHARED_MODULE_PREFIX}bcid_gmsh${CMAKE_SHARED_MODULE_SUFFIX})
set(BCID_GMSH_MODULE_BUILD_PATH ${PROJECT_BINARY_DIR}/lib/${BCID_GMSH_MODULE_FILE})
set(BCID_GMSH_MODULE_INSTALL_PATH ${CMAKE_INSTALL_FULL_LIBDIR}/bcid/${BCID_GMSH_MODULE_FILE})

configure_file(src/bcid/config.hpp.in ${PROJECT_BINARY_DIR}/generated/bcid/config.hpp @ONLY)

add_subdirectory(src/bcid)

if(BCID_BUILD_APP)
    add_subdirectory(app)
endif()
if(BCID_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(BCID_BUILD_BENCHMARKS)
    add_subdirectory(bench)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS bcid EXPORT bcidTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(BCID_WITH_GMSH)
    install(TARGETS bcid_gmsh LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/bcid)
endif()
install(DIRECTORY src/bcid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/bcid/config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bcid)
install(EXPORT bcidTargets NAMESPACE bcid:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bcid)
configure_package_config_file(cmake/bcidConfig.cmake.in ${PROJECT_BINARY_DIR}/bcidConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bcid)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bcidConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bcidConfig.cmake ${PROJECT_BINARY_DIR}/bcidConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bcid)
