# Server benchmarks (reported in docs/api.md, never asserted in tests).
#  bench_json_decode  Google Benchmark: fast simdjson decoder vs protobuf's
#                     JsonStringToMessage on a 5 x 9000 x 4 request.
#  bench_server_latency  in-process server on loopback: p50/p90/p99 of gRPC,
#                     REST JSON, REST protobuf round trips and cache hits.
#  run_wrk.sh         small-request REST throughput with wrk + RSS over 60 s.
#  run_soak.sh        saturation and soak with bench_load_mix and wrk.
find_package(benchmark REQUIRED)
add_executable(bench_json_decode json_decode_bench.cc)
target_link_libraries(bench_json_decode PRIVATE bid_server_transport benchmark::benchmark)
add_executable(bench_server_latency server_latency_bench.cc)
target_link_libraries(bench_server_latency PRIVATE bid_server_app)
# bench_assess_latency  AssessBalance (two IMUs, 5 x 9000) over gRPC, cache on
#                     and missing, against IdentifySystem of the derived states.
add_executable(bench_assess_latency assess_latency_bench.cc)
target_link_libraries(bench_assess_latency PRIVATE bid_server_app bid_imu bid_control)
# bench_load_mix      mixed gRPC / REST load (closed loop or a fixed rate) on a
#                     running server, sampling its RSS and open fds; run by
#                     run_soak.sh (docs/RELIABILITY.md, "Load and soak").
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(bench_load_mix load_mix.cc)
target_link_libraries(bench_load_mix PRIVATE bid_proto CLI11::CLI11 PkgConfig::BENCH_HTTPLIB
  Eigen3::Eigen)
target_include_directories(bench_load_mix PRIVATE ${PROJECT_SOURCE_DIR})
