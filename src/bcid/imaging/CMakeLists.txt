# bcid_imaging (bcid::imaging): the image path, in its own library because it pulls ITK (image
# I/O, Apache-2.0), more of VTK (label surfaces) and optionally CGAL (meshing, GPL).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral)
# For the installed package (bcid-imaging.pc lists them by path).
set(BCID_ITK_LIBRARIES ${ITK_LIBRARIES} CACHE INTERNAL "ITK libraries of bcid_imaging")

add_library(bcid_imaging STATIC
    image3.cpp
    image_io.cpp
    surface_from_labels.cpp
    voxelize.cpp
    dice.cpp
    warp_image.cpp)
add_library(bcid::imaging ALIAS bcid_imaging)
target_compile_features(bcid_imaging PUBLIC cxx_std_20)
set_target_properties(bcid_imaging PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME imaging)
target_link_libraries(bcid_imaging
    PUBLIC bcid::bcid
    PRIVATE $<BUILD_INTERFACE:bcid::warnings> TBB::tbb ZLIB::ZLIB ${ITK_LIBRARIES} VTK::CommonCore VTK::CommonDataModel
            VTK::FiltersCore VTK::FiltersGeneral $<BUILD_INTERFACE:nanoflann::nanoflann>)
# ITK's headers are third-party: no warnings from them.
target_include_directories(bcid_imaging SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
# Debian's ITK 5.2 detects GCC only ("Unsupported compiler" otherwise): clang, the sanitizer and
# fuzzing build's compiler, gets what that detection would give it (cmake/itk_clang_compat.h).
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_compile_options(bcid_imaging PRIVATE -include ${PROJECT_SOURCE_DIR}/cmake/itk_clang_compat.h)
endif()
if(BCID_WITH_CGAL)
    find_package(CGAL 5.5 REQUIRED)
    target_sources(bcid_imaging PRIVATE mesh_from_labels.cpp)
    target_link_libraries(bcid_imaging PRIVATE CGAL::CGAL)
    set(BCID_IMAGING_CGAL_NOTE ", tetrahedral meshing by CGAL Mesh_3" CACHE INTERNAL "")
else()
    set(BCID_IMAGING_CGAL_NOTE "" CACHE INTERNAL "")
endif()
