target_sources(bcid_tests PRIVATE
    test_module_loader.cpp
    test_gmsh_child.cpp
    test_read_mesh.cpp
    test_read_surface.cpp
    test_write_mesh.cpp
    test_write_surface.cpp
    test_read_arrays.cpp
    test_read_target.cpp
    test_input_guard.cpp
    test_legacy_vtk_check.cpp
    test_xml_vtk_check.cpp
    test_surface_file_check.cpp)
# The tests read written files back with VTK itself, independently of bcid's readers.
target_link_libraries(bcid_tests PRIVATE ${VTK_LIBRARIES})
