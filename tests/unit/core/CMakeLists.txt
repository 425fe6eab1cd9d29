target_sources(bcid_tests PRIVATE test_atomic_file.cpp test_units.cpp)
