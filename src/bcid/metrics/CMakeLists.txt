# sources of bcid::metrics
target_sources(bcid PRIVATE
    statistics.cpp
    von_mises_error.cpp
    displacement_error.cpp
    surface_distance.cpp
    force_localisation.cpp
    force_direction.cpp
    force_comparison.cpp
    nearest_node.cpp
    force_near_truth.cpp
    constraint_regions.cpp
    force_balance.cpp
    nodes_under_data.cpp
    force_recovery.cpp)
