find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(bcid_tests)
target_link_libraries(bcid_tests PRIVATE bcid::bcid bcid::warnings GTest::gtest GTest::gtest_main TBB::tbb)
target_include_directories(bcid_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(support)
add_subdirectory(unit/core)
add_subdirectory(unit/mesh)
add_subdirectory(unit/linalg)
add_subdirectory(unit/geometry)
add_subdirectory(unit/fem)
add_subdirectory(unit/constraints)
add_subdirectory(unit/solver)
add_subdirectory(unit/simulation)
add_subdirectory(unit/registration)
add_subdirectory(unit/metrics)

# OMP_THREAD_LIMIT=1: see app/launcher.cpp (CHOLMOD starts 4 OpenMP threads for a trivial loop).
gtest_discover_tests(bcid_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_THREAD_LIMIT=1")

# End-to-end checks of the command-line tool (exit codes, outputs, meshio as a client).
if(BCID_BUILD_APP)
    add_subdirectory(cli)
endif()
