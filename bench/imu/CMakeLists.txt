find_package(benchmark REQUIRED)
add_executable(bench_imu imu_bench.cc)
target_link_libraries(bench_imu PRIVATE bid_imu bid_identification bid_control benchmark::benchmark)
