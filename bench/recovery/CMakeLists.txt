# Benchmarks of bid_recovery (reported in docs/recovery.md, never asserted).
find_package(benchmark REQUIRED)
add_executable(bench_recovery bench_recovery.cc)
target_link_libraries(bench_recovery PRIVATE bid_recovery bid_delay benchmark::benchmark)
# Window-start study (docs/recovery.md "Window start"): Cramer-Rao bounds and
# fit errors for t1 = maximum excursion vs t1 = end of the push.
add_executable(recovery_fit_start_study fit_start_study.cc)
target_link_libraries(recovery_fit_start_study PRIVATE bid_recovery bid_delay)
