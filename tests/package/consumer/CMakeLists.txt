# A project that uses an installed bcid as its peers' packages are used: find_package, one target
# per component. The image path is built when the installed bcid has it (IMAGING=ON requires it).
cmake_minimum_required(VERSION 3.20)
project(bcid_consumer LANGUAGES CXX)  # C is not needed: ITK stays inside bcid's module
option(IMAGING "Also build the imaging consumer (find_package(bcid COMPONENTS imaging))" OFF)
if(IMAGING)
    find_package(bcid 0.1 REQUIRED COMPONENTS imaging)
else()
    find_package(bcid 0.1 REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bcid::bcid bcid::serial_openmp)  # the latter: opt-in, one-thread OpenMP regions inline
if(IMAGING)
    add_executable(consumer_imaging imaging.cpp)
    target_link_libraries(consumer_imaging PRIVATE bcid::imaging)
endif()
