# sources of bcid::geometry
target_sources(bcid PRIVATE
    degenerate_triangle.cpp
    vertex_normals.cpp
    pn_triangle.cpp
    bvh.cpp
    closest_point.cpp
    point_feature_distance.cpp
    pn_surface.cpp
    point_tree.cpp
    point_normals.cpp
    principal_axes.cpp
    rotation_samples.cpp
    farthest_point_sampling.cpp
    winding_number.cpp)
