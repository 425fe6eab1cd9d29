target_sources(bcid_tests PRIVATE test_units.cpp)
