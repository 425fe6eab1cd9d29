# tests of bcid::geometry (PN surface, closest point, BVH)
target_sources(bcid_tests PRIVATE
    test_aabb.cpp
    test_bvh.cpp
    test_degenerate_triangle.cpp
    test_vertex_normals.cpp
    test_pn_triangle.cpp
    test_closest_point.cpp
    test_point_feature_distance.cpp
    test_pn_surface.cpp
    test_pn_creases.cpp
    test_point_tree.cpp
    test_point_normals.cpp
    test_principal_axes.cpp
    test_rotation_samples.cpp
    test_farthest_point_sampling.cpp
    test_winding_number.cpp)
