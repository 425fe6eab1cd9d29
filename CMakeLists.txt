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
option(BCID_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; use with BCID_SANITIZE)" OFF)
option(BCID_BUILD_PYTHON "Build the Python package (pybind11, python3-dev; needs the app)" ${BCID_TOP_LEVEL})
# Eigen, fmt and GoogleTest parsed once per target instead of once per file (bench/RESULTS.md,
# Build time).
option(BCID_PRECOMPILED_HEADERS "Precompile the third-party headers most files include" ON)
# Copyleft back-ends (see README, section Licences).
option(BCID_WITH_CHOLMOD "Sparse Cholesky by CHOLMOD (SuiteSparse; supernodal module is GPL)" ON)
option(BCID_WITH_GMSH "Read and write Gmsh .msh files through the Gmsh SDK (GPL)" ON)
# The image path (bcid_imaging): NIfTI, NRRD and MetaImage through ITK (Apache-2.0).
option(BCID_WITH_IMAGING "Images: label surfaces, voxelizing, warping, Dice (ITK, libinsighttoolkit5-dev)" ON)
option(BCID_WITH_CGAL "Tetrahedral meshing of label images and surfaces by CGAL Mesh_3 (GPL; needs BCID_WITH_IMAGING)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(bcid_warnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The core's VTK: every VTK library whose symbols the core calls itself (a static library's
# consumer links them by name: bcid.pc, bcidConfig.cmake), CommonExecutionModel (vtkAlgorithm),
# CommonMisc (vtkErrorCode) and IOCore (vtkWriter, the XML blocks' decompressors) included, not
# only the ones that bring them; IOGeometry (STL, OBJ: it pulls rendering and image I/O) only in
# the module bcid_vtk_geometry.
set(BCID_VTK_COMPONENTS CommonCore CommonDataModel CommonExecutionModel CommonMisc FiltersCore IOCore
    IOXML IOLegacy IOPLY)
find_package(VTK 9.1 REQUIRED COMPONENTS ${BCID_VTK_COMPONENTS} IOGeometry)
find_package(TBB REQUIRED)
# zlib (the licence of the same name): inflating compressed VTK XML blocks before VTK trusts them.
find_package(ZLIB REQUIRED)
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
# bcid's modules, loaded with dlopen on first use (src/bcid/mesh/io/module_loader.cpp): bcid_gmsh
# links Gmsh (.msh files), bcid_vtk_geometry VTK's IOGeometry (STL and OBJ), bcid_itk ITK's image
# I/O, so that commands that touch none of them never load their libraries.
include(GNUInstallDirs)
# The modules are found relative to the binary that holds bcid's code: in the build tree at
# lib/bcid/ beside it or one level up, installed at the install tree's relative path from the
# binaries to the libraries. No absolute path of the build or source tree is installed.
set(BCID_GMSH_MODULE_FILE ${CMAKE_SHARED_MODULE_PREFIX}bcid_gmsh${CMAKE_SHARED_MODULE_SUFFIX})
set(BCID_VTK_GEOMETRY_MODULE_FILE
    ${CMAKE_SHARED_MODULE_PREFIX}bcid_vtk_geometry${CMAKE_SHARED_MODULE_SUFFIX})
set(BCID_ITK_MODULE_FILE ${CMAKE_SHARED_MODULE_PREFIX}bcid_itk${CMAKE_SHARED_MODULE_SUFFIX})
file(RELATIVE_PATH BCID_MODULE_DIR_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/bcid)
set(BCID_MODULE_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/bcid)
set(BCID_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python package (relative to the prefix)")
file(RELATIVE_PATH BCID_MODULE_DIR_FROM_PYTHON ${CMAKE_INSTALL_PREFIX}/${BCID_PYTHON_INSTALL_DIR}/bcid
     ${CMAKE_INSTALL_FULL_LIBDIR}/bcid)
# The back-ends and the licence the build carries (bcid --version, summary.json).
set(BCID_VTK_VERSION ${VTK_VERSION})
set(BCID_EIGEN_VERSION ${Eigen3_VERSION})
set(BCID_GMSH_VERSION "")
if(BCID_WITH_GMSH)
    file(STRINGS ${GMSH_INCLUDE_DIR}/gmsh.h _gmsh_version REGEX "#define GMSH_API_VERSION \"")
    string(REGEX REPLACE ".*\"([^\"]*)\".*" "\\1" BCID_GMSH_VERSION "${_gmsh_version}")
endif()
if(BCID_WITH_CGAL AND NOT BCID_WITH_IMAGING)
    message(FATAL_ERROR "BCID_WITH_CGAL needs BCID_WITH_IMAGING (CGAL meshes the images that ITK reads)")
endif()
if(BCID_WITH_CGAL)
    find_package(CGAL 5.5 REQUIRED)
    set(BCID_CGAL_VERSION ${CGAL_VERSION})
endif()
if(BCID_WITH_IMAGING)
    find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon)
    set(BCID_ITK_VERSION "${ITK_VERSION_MAJOR}.${ITK_VERSION_MINOR}.${ITK_VERSION_PATCH}")
endif()
if(BCID_WITH_CGAL)
    # CGAL's Mesh_3 is GPL-3.0-or-later: with it the combined work is GPL-3.0-or-later.
    set(BCID_LICENCE "GPL-3.0-or-later")
elseif(BCID_WITH_CHOLMOD OR BCID_WITH_GMSH)
    set(BCID_LICENCE "GPL-2.0-or-later")
else()
    set(BCID_LICENCE "BSD-3-Clause")
endif()

configure_file(src/bcid/config.hpp.in ${PROJECT_BINARY_DIR}/generated/bcid/config.hpp @ONLY)
# Paths of the source tree, for the tests and benchmarks only (never installed).
configure_file(tests/support/source_tree.hpp.in ${PROJECT_BINARY_DIR}/generated-dev/bcid/source_tree.hpp @ONLY)

add_subdirectory(src/bcid)

if(BCID_BUILD_APP)
    add_subdirectory(app)
    add_subdirectory(report)
endif()
if(BCID_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(BCID_BUILD_BENCHMARKS)
    add_subdirectory(bench)
endif()
if(BCID_BUILD_PYTHON AND BCID_BUILD_APP AND NOT BCID_SANITIZE)
    add_subdirectory(python)
endif()
if(BCID_BUILD_FUZZERS)
    add_subdirectory(fuzz)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS bcid bcid_serial_openmp bcid_parallel_blas EXPORT bcidTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/bcid/objects)
install(TARGETS bcid_vtk_geometry LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/bcid)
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
# pkg-config: bcid.pc, relocatable (its prefix is found from the .pc file's own directory). The
# library is static, so what it links is in Requires.private and Libs.private (VTK ships no .pc
# files in Debian: its libraries by path).
set(_bcid_pc_private "")
foreach(_c ${BCID_VTK_COMPONENTS})
    string(APPEND _bcid_pc_private " $<TARGET_LINKER_FILE:VTK::${_c}>")
endforeach()
if(BCID_WITH_CHOLMOD)
    string(APPEND _bcid_pc_private " ${CHOLMOD_LIBRARY} -llapack -lblas")
endif()
if(CMAKE_DL_LIBS)
    string(APPEND _bcid_pc_private " -l${CMAKE_DL_LIBS}")
endif()
file(RELATIVE_PATH _bcid_pc_to_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" _bcid_pc_to_prefix "${_bcid_pc_to_prefix}")
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/bcid.pc CONTENT "prefix=\${pcfiledir}/${_bcid_pc_to_prefix}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: bcid
Description: ${PROJECT_DESCRIPTION} (licence of this build: ${BCID_LICENCE})
Version: ${PROJECT_VERSION}
Requires: eigen3 fmt
Requires.private: tbb zlib
Libs: -L\${libdir} -lbcid
Libs.private:${_bcid_pc_private} -lpthread
Cflags: -I\${includedir}
")
install(FILES ${PROJECT_BINARY_DIR}/bcid.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# The image path as a component: find_package(bcid COMPONENTS imaging) gives bcid::imaging
# (bcidImagingTargets.cmake, with VTK's filters and CGAL found for it), pkg-config bcid-imaging.
# ITK is not among them: only the module libbcid_itk.so links it.
if(BCID_WITH_IMAGING)
    install(TARGETS bcid_imaging EXPORT bcidImagingTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(TARGETS bcid_itk LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/bcid)
    install(EXPORT bcidImagingTargets NAMESPACE bcid:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bcid)
    set(_bcid_imaging_pc_private "")
    foreach(_c FiltersCore FiltersGeneral CommonExecutionModel CommonMisc)
        string(APPEND _bcid_imaging_pc_private " $<TARGET_LINKER_FILE:VTK::${_c}>")
    endforeach()
    if(BCID_WITH_CGAL)
        string(APPEND _bcid_imaging_pc_private " -lmpfr -lgmp")
    endif()
    file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/bcid-imaging.pc CONTENT "prefix=\${pcfiledir}/${_bcid_pc_to_prefix}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: bcid-imaging
Description: bcid's image path: NIfTI, NRRD and MetaImage through ITK, label surfaces, voxelizing, warping, Dice${BCID_IMAGING_CGAL_NOTE} (licence of this build: ${BCID_LICENCE})
Version: ${PROJECT_VERSION}
Requires: bcid
Libs: -L\${libdir} -lbcid_imaging
Libs.private:${_bcid_imaging_pc_private}
Cflags: -I\${includedir}
")
    install(FILES ${PROJECT_BINARY_DIR}/bcid-imaging.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
