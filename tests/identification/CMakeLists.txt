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
bid_add_gtest(lag_products_isa_tests
  SOURCES lag_products_isa_test.cc
  LIBS bid_identification
  LABELS identification)
