target_sources(bcid PRIVATE
    node_selection.cpp
    obstacles.cpp
    prescribed_motion.cpp
    contact_constraints.cpp
    direct_simulation.cpp
    paper_scenarios.cpp)
