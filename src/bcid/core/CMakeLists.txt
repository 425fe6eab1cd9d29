target_sources(bcid PRIVATE error.cpp units.cpp)
