target_sources(bcid PRIVATE
    absolute_loads.cpp)
