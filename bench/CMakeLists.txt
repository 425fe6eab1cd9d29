find_package(benchmark REQUIRED)
add_executable(bcid_benchmarks
    bench_main.cpp
    bench_fem.cpp
    bench_constraints.cpp
    bench_registration.cpp
    bench_geometry.cpp)
target_link_libraries(bcid_benchmarks PRIVATE bcid::bcid bcid::serial_openmp bcid::parallel_blas bcid::warnings benchmark::benchmark TBB::tbb)
target_include_directories(bcid_benchmarks PRIVATE ${PROJECT_BINARY_DIR}/generated-dev)
