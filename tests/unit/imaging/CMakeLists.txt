# tests of bcid::imaging (suites Image3, ImageIo, Voxelize, Dice, WarpImage, SurfaceFromLabels,
# MeshFromLabels, MeshFromSurface)
target_sources(bcid_tests PRIVATE
    test_image3.cpp
    test_image_io.cpp
    test_voxelize.cpp
    test_dice.cpp
    test_warp_image.cpp
    test_surface_from_labels.cpp)
if(BCID_WITH_CGAL)
    target_sources(bcid_tests PRIVATE test_mesh_from_labels.cpp)
endif()
target_link_libraries(bcid_tests PRIVATE bcid::imaging)
