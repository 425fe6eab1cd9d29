target_sources(bcid PRIVATE
    constraint_set.cpp
    fixed_constraints.cpp
    delassus.cpp
    gauss_seidel.cpp
    constraint_solver.cpp)
