# Tests of bid_recovery (Zelei et al. 2021 fits, statistics, DDE simulation).
bid_add_gtest(recovery_tests
  SOURCES
    pendulum_model_test.cc
    tilt_angle_test.cc
    savitzky_golay_test.cc
    delayed_signal_test.cc
    recovery_window_test.cc
    fixed_delay_fit_test.cc
    dde_simulator_test.cc
    recovery_fit_test.cc
    output_error_fit_test.cc
    force_release_fit_test.cc
    descriptive_stats_test.cc
    t_tests_test.cc
    subject_summary_test.cc
  LIBS bid_recovery bid_delay
  LABELS recovery)
