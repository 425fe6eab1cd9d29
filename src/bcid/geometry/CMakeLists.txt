# sources of bcid::geometry
target_sources(bcid PRIVATE
    degenerate_triangle.cpp
    vertex_normals.cpp
    pn_triangle.cpp
    bvh.cpp
    closest_point.cpp
    pn_surface.cpp
    principal_axes.cpp
    rotation_samples.cpp
    farthest_point_sampling.cpp)
