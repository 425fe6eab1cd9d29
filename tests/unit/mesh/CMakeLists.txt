target_sources(bcid_tests PRIVATE
    test_tet_mesh.cpp
    test_surface_mesh.cpp
    test_extract_boundary.cpp
    test_mesh_quality.cpp
    test_beam_mesh.cpp
    test_merge_vertices.cpp
    test_repair_surface.cpp)
add_subdirectory(io)
