# bid_recovery: fitting delayed-PD balance models to push recoveries
# (Zelei, Milton, Stepan & Insperger 2021).
find_package(Ceres REQUIRED)
find_package(Boost 1.74 REQUIRED)

add_library(bid_recovery
  pendulum_model.cc
  tilt_angle.cc
  savitzky_golay.cc
  recovery_window.cc
  delayed_signal.cc
  fixed_delay_fit.cc
  ceres_delay_refinement.cc
  output_error_fit.cc
  recovery_fit.cc
  descriptive_stats.cc
  t_tests.cc
  subject_summary.cc
  dde_simulator.cc
)
target_link_libraries(bid_recovery
  PUBLIC bid_common bid_delay
  PRIVATE Ceres::ceres Boost::headers)
