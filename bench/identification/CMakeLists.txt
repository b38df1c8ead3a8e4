find_package(benchmark REQUIRED)
add_executable(bench_identification bench_identification.cc)
target_link_libraries(bench_identification PRIVATE bid_identification
  benchmark::benchmark)
# The per-lag GEMM baseline, compiled once per instruction set so that each
# lag-product clone is compared with Eigen vectorised for the same ISA
# (gemm_per_lag.cc explains the renamed Eigen namespace).
foreach(isa_flags "Sse2;" "Avx2;-mavx2;-mfma" "Avx512;-mavx512f;-mavx2;-mfma")
  list(POP_FRONT isa_flags isa)
  add_library(bench_gemm_per_lag_${isa} OBJECT gemm_per_lag.cc)
  target_include_directories(bench_gemm_per_lag_${isa} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(bench_gemm_per_lag_${isa} PRIVATE
    BID_GEMM_NAME=GemmPerLagSums${isa} BID_GEMM_SIMD_NAME=GemmPerLagSimd${isa}
    BID_GEMM_EIGEN_NAMESPACE=BidGemmEigen${isa})
  target_compile_options(bench_gemm_per_lag_${isa} PRIVATE ${isa_flags})
  target_link_libraries(bench_gemm_per_lag_${isa} PRIVATE Eigen3::Eigen)
  target_link_libraries(bench_identification PRIVATE bench_gemm_per_lag_${isa})
endforeach()
add_executable(bench_ml_gmm bench_ml_gmm.cc)
target_link_libraries(bench_ml_gmm PRIVATE bid_identification bid_control
  benchmark::benchmark)
# Accuracy table of docs/identification.md (ML / GMM / CR(10) section).
add_executable(ml_gmm_accuracy ml_gmm_accuracy.cc)
target_link_libraries(ml_gmm_accuracy PRIVATE bid_identification bid_control)
