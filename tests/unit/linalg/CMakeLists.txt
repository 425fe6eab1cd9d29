target_sources(bcid_tests PRIVATE
    test_polar_decomposition.cpp
    test_sparse_solver.cpp
    test_parallel_blas.cpp
    test_assembly_pattern.cpp)
if(BCID_WITH_CHOLMOD)
    # test_sparse_solver.cpp compares with CHOLMOD called through Eigen's wrapper.
    target_include_directories(bcid_tests PRIVATE ${CHOLMOD_INCLUDE_DIR})
    target_link_libraries(bcid_tests PRIVATE ${CHOLMOD_LIBRARY})
endif()
