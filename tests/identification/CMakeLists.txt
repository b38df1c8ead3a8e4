bid_add_gtest(identification_tests
  SOURCES
    autocorrelation_test.cc
    estimators_test.cc
    mvar_floquet_test.cc
    real_data_test.cc
    scalar_analytic_test.cc
    trials_test.cc
    uncertainty_test.cc
  LIBS bid_identification
  LABELS identification)
if(TARGET identification_tests)
  # The shared recordings sit beside the repository (read in place).
  target_compile_definitions(identification_tests PRIVATE
    BALANCE_ID_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
endif()
bid_add_gtest(simd_clone_tests
  SOURCES lag_products_isa_test.cc smoother_pass_test.cc
  LIBS bid_identification
  LABELS identification)
bid_add_gtest(identification_ml_gmm_tests
  SOURCES ml_gmm_test.cc anderson_acceleration_test.cc
  LIBS bid_identification bid_control
  LABELS identification)
