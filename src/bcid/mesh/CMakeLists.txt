target_sources(bcid PRIVATE
    tet_mesh.cpp
    surface_mesh.cpp
    extract_boundary.cpp
    mesh_quality.cpp
    beam_mesh.cpp
    merge_vertices.cpp
    repair_surface.cpp)
add_subdirectory(io)
