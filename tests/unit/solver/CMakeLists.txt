target_sources(bcid_tests PRIVATE
    test_static_solve.cpp
    test_continuation.cpp)
