target_sources(bcid PRIVATE
    polar_decomposition.cpp
    sparse_solver.cpp
    blas_threads.cpp
    assembly_pattern.cpp
    inverse_block.cpp)
