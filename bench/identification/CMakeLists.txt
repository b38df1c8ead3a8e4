find_package(benchmark REQUIRED)
add_executable(bench_identification bench_identification.cc)
target_link_libraries(bench_identification PRIVATE bid_identification
  benchmark::benchmark)
add_executable(bench_ml_gmm bench_ml_gmm.cc)
target_link_libraries(bench_ml_gmm PRIVATE bid_identification bid_control
  benchmark::benchmark)
# Accuracy table of docs/identification.md (ML / GMM / CR(10) section).
add_executable(ml_gmm_accuracy ml_gmm_accuracy.cc)
target_link_libraries(ml_gmm_accuracy PRIVATE bid_identification bid_control)
