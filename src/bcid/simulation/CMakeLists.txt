target_sources(bcid PRIVATE
    node_selection.cpp
    fixed_constraints.cpp
    obstacles.cpp
    contact_constraints.cpp
    static_solve.cpp
    direct_simulation.cpp
    paper_scenarios.cpp)
