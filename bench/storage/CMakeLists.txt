# Cache benchmarks (reported in docs/storage.md, never asserted in tests).
#  bench_cache_hit  Google Benchmark: Get latency p50/p99 of a 16 kB hit when
#                   idle (the same-run baseline), beside a thread writing
#                   1.4 MB values continuously, beside another process that
#                   holds the write lock, and with both.
find_package(benchmark REQUIRED)
add_executable(bench_cache_hit cache_hit_bench.cc)
target_link_libraries(bench_cache_hit PRIVATE bid_storage benchmark::benchmark)
