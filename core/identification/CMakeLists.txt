# bid_identification: CR(m), OLS, MVAR(p) and Floquet estimators of
# Lee, Zhang & Hogan (2021). Pure numerics on Eigen.
add_library(bid_identification
  autocorrelation.cc
  diagnostics.cc
  estimators.cc
  floquet.cc
  lag_products.cc
  mvar.cc
  pseudo_inverse.cc
  trials.cc)
target_link_libraries(bid_identification PUBLIC bid_common)
# The lag-product kernel relies on a*b+c contracting to FMA in its AVX2 /
# AVX-512 clones (results stay within rounding of the naive sum; tested).
set_source_files_properties(lag_products.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=fast;-Wno-psabi")
# Maximum likelihood (EM) and two-step GMM beyond CR(m).
target_sources(bid_identification PRIVATE
  gmm_estimator.cc
  iterative_diagnostics.cc
  anderson_acceleration.cc
  ml_estimator.cc
  smoother_pass.cc)
# The E-step pass's clones agree bit for bit only without FMA contraction.
set_source_files_properties(smoother_pass.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-Wno-psabi" SKIP_PRECOMPILE_HEADERS ON)
