target_sources(bcid PRIVATE atomic_file.cpp build_info.cpp error.cpp units.cpp)
