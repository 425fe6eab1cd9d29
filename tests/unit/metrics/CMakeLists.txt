# tests of bcid::metrics (suites Statistics, VonMisesError, MetricsDisplacementError,
# SurfaceDistance, Force*, NearestNode, ConstraintRegions, NodesUnderData)
target_sources(bcid_tests PRIVATE
    test_statistics.cpp
    test_von_mises_error.cpp
    test_displacement_error.cpp
    test_surface_distance.cpp
    test_force_localisation.cpp
    test_force_direction.cpp
    test_force_comparison.cpp
    test_nearest_node.cpp
    test_force_near_truth.cpp
    test_constraint_regions.cpp
    test_force_balance.cpp
    test_nodes_under_data.cpp
    test_force_recovery.cpp)
