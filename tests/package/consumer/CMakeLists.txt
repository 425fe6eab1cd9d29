# A project that uses an installed bcid as its peers' packages are used: find_package, one target.
cmake_minimum_required(VERSION 3.20)
project(bcid_consumer LANGUAGES CXX)
find_package(bcid 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bcid::bcid)
