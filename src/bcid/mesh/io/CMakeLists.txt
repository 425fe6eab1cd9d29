target_sources(bcid PRIVATE
    read_mesh.cpp
    read_arrays.cpp
    read_surface.cpp
    read_target.cpp
    point_table.cpp
    vtk_poly_reader.cpp
    write_mesh.cpp
    write_surface.cpp
    file_access.cpp
    input_guard.cpp
    legacy_vtk_check.cpp
    xml_vtk_check.cpp
    surface_file_check.cpp
    gmsh_session.cpp
    module_loader.cpp
    vtk_geometry_loader.cpp
    vtk_convert.cpp
    vtu_grid.cpp)

# VTK's IOGeometry (STL and OBJ readers and writers) pulls rendering, image I/O and codecs, about
# a quarter of the tool's start-up: it lives in a module that vtk_geometry_loader.cpp dlopens on
# first STL or OBJ use.
add_library(bcid_vtk_geometry MODULE vtk_geometry_module.cpp)
target_compile_features(bcid_vtk_geometry PRIVATE cxx_std_20)
target_link_libraries(bcid_vtk_geometry PRIVATE bcid::warnings VTK::IOGeometry VTK::CommonExecutionModel)
set_target_properties(bcid_vtk_geometry PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY $<1:${PROJECT_BINARY_DIR}/lib/bcid>
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
add_dependencies(bcid bcid_vtk_geometry)

# Gmsh (GPL, ~90 shared libraries, most of the tool's start-up time) lives in a module that
# gmsh_loader.cpp dlopens on first .msh use, so commands that touch no .msh never load it.
if(BCID_WITH_GMSH)
    target_sources(bcid PRIVATE gmsh_loader.cpp gmsh_child.cpp)
    add_library(bcid_gmsh MODULE gmsh_module.cpp)
    target_compile_features(bcid_gmsh PRIVATE cxx_std_20)
    target_include_directories(bcid_gmsh PRIVATE ${GMSH_INCLUDE_DIR})
    target_link_libraries(bcid_gmsh PRIVATE bcid::warnings ${GMSH_LIBRARY})
    # $<1:...>: the same directory for every configuration, where gmsh_loader.cpp looks.
    set_target_properties(bcid_gmsh PROPERTIES
        LIBRARY_OUTPUT_DIRECTORY $<1:${PROJECT_BINARY_DIR}/lib/bcid>
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON)
    # Whatever links bcid can read .msh in the build tree.
    add_dependencies(bcid bcid_gmsh)
endif()
