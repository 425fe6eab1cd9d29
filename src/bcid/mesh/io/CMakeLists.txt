target_sources(bcid PRIVATE
    read_mesh.cpp
    read_surface.cpp
    write_mesh.cpp
    write_surface.cpp
    file_access.cpp
    gmsh_session.cpp
    vtk_convert.cpp)
