target_sources(bcid_tests PRIVATE
    test_constraint_set.cpp
    test_gauss_seidel.cpp
    test_constraint_solver.cpp)
