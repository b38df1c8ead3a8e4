bid_add_gtest(common_tests
  SOURCES
    check_test.cc
    core_error_arguments_test.cc
  LIBS bid_identification bid_control bid_delay bid_recovery bid_strategy
  LABELS common)
