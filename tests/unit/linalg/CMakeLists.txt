target_sources(bcid_tests PRIVATE
    test_polar_decomposition.cpp
    test_sparse_solver.cpp
    test_assembly_pattern.cpp)
