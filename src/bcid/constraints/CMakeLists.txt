target_sources(bcid PRIVATE
    constraint_set.cpp
    delassus.cpp
    gauss_seidel.cpp
    constraint_solver.cpp)
