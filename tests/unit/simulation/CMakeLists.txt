target_sources(bcid_tests PRIVATE
    test_node_selection.cpp
    test_direct_simulation.cpp
    test_obstacles.cpp
    test_prescribed_motion.cpp
    test_load_path.cpp
    test_contact_simulation.cpp
    test_core_entry.cpp
    test_friction.cpp)
