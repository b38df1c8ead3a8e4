# Client benchmarks: CSV parse rate against same-run strtod / istream
# baselines (Google Benchmark), and a cohort generator for the end-to-end
# throughput script (cohort_throughput.sh).
if(NOT TARGET bid_clients)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(bench_clients_parse csv_parse_bench.cc)
target_link_libraries(bench_clients_parse PRIVATE bid_clients benchmark::benchmark)
add_executable(bench_clients_make_cohort make_cohort.cc)
target_link_libraries(bench_clients_make_cohort PRIVATE bid_clients)
