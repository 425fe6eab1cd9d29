# tests of bcid::configurations (suite AbsoluteLoads)
target_sources(bcid_tests PRIVATE
    test_absolute_loads.cpp)
