# bcid_imaging (bcid::imaging): the image path, in its own library because it pulls more of VTK
# (label surfaces) and optionally CGAL (meshing, GPL). ITK (image I/O, Apache-2.0: 14 shared
# libraries) is linked by the module bcid_itk alone, which itk_loader.cpp dlopens on the first
# image read or written, so that commands without images start without it.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersGeneral)

add_library(bcid_imaging STATIC
    image3.cpp
    image_io.cpp
    itk_loader.cpp
    surface_from_labels.cpp
    voxelize.cpp
    dice.cpp
    warp_image.cpp)
add_library(bcid::imaging ALIAS bcid_imaging)
target_compile_features(bcid_imaging PUBLIC cxx_std_20)
set_target_properties(bcid_imaging PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME imaging)
target_link_libraries(bcid_imaging
    PUBLIC bcid::bcid
    PRIVATE $<BUILD_INTERFACE:bcid::warnings> TBB::tbb ZLIB::ZLIB VTK::CommonCore VTK::CommonDataModel
            VTK::FiltersCore VTK::FiltersGeneral $<BUILD_INTERFACE:nanoflann::nanoflann>)

add_library(bcid_itk MODULE itk_module.cpp)
target_compile_features(bcid_itk PRIVATE cxx_std_20)
target_link_libraries(bcid_itk PRIVATE bcid::warnings ${ITK_LIBRARIES})
# ITK's headers are third-party: no warnings from them.
target_include_directories(bcid_itk SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
# Debian's ITK 5.2 detects GCC only ("Unsupported compiler" otherwise): clang, the sanitizer and
# fuzzing build's compiler, gets what that detection would give it (cmake/itk_clang_compat.h).
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_compile_options(bcid_itk PRIVATE -include ${PROJECT_SOURCE_DIR}/cmake/itk_clang_compat.h)
endif()
set_target_properties(bcid_itk PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY $<1:${PROJECT_BINARY_DIR}/lib/bcid>
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
add_dependencies(bcid_imaging bcid_itk)
if(BCID_WITH_CGAL)
    find_package(CGAL 5.5 REQUIRED)
    target_sources(bcid_imaging PRIVATE mesh_from_labels.cpp)
    target_link_libraries(bcid_imaging PRIVATE CGAL::CGAL)
    set(BCID_IMAGING_CGAL_NOTE ", tetrahedral meshing by CGAL Mesh_3" CACHE INTERNAL "")
else()
    set(BCID_IMAGING_CGAL_NOTE "" CACHE INTERNAL "")
endif()
