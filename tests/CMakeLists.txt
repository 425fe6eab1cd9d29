find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(bcid_tests)
target_link_libraries(bcid_tests PRIVATE bcid::bcid bcid::serial_openmp bcid::parallel_blas bcid::warnings GTest::gtest GTest::gtest_main TBB::tbb)
target_include_directories(bcid_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated-dev)
if(BCID_PRECOMPILED_HEADERS)
    target_precompile_headers(bcid_tests PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Sparse>
                              <fmt/format.h> <vector> <string> <random> <cmath>)
endif()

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
add_subdirectory(unit/configurations)
add_subdirectory(unit/metrics)
if(BCID_WITH_IMAGING)
    add_subdirectory(unit/imaging)
endif()

# OMP_THREAD_LIMIT=1: see app/launcher.cpp (CHOLMOD starts 4 OpenMP threads for a trivial loop);
# OPENBLAS_NUM_THREADS=1 as the launcher sets it too.
gtest_discover_tests(bcid_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")

# End-to-end checks of the command-line tool (exit codes, outputs, meshio as a client).
if(BCID_BUILD_APP)
    # The configuration readers of app/ (their limits) are unit-tested here too.
    target_sources(bcid_tests PRIVATE unit/app/test_json_reader.cpp)
    target_link_libraries(bcid_tests PRIVATE bcid_app_lib)
    add_subdirectory(cli)
endif()
