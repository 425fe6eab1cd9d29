target_sources(bcid PRIVATE
    static_solve.cpp
    continuation.cpp)
