bid_add_gtest(imu_tests
  SOURCES
    accelerometer_tilt_test.cc
    bad_input_test.cc
    dip_end_to_end_test.cc
    parallel_trials_test.cc
    single_pendulum_test.cc
    sway_measures_test.cc
    synthetic_imu_test.cc
    xsens_real_data_test.cc
  LIBS bid_imu bid_identification bid_control
  LABELS imu)
# Shared real recordings (read in place; never copied): GTEST_SKIP when absent.
if(TARGET imu_tests)
  target_compile_definitions(imu_tests PRIVATE
    BALANCE_ID_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
endif()
