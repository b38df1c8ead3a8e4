# bid_imu: body-worn IMU recordings to sway states (alignment, gyro bias,
# complementary-filter tilt), synthetic IMUs on the core/control pendulums,
# and the classical sway measures of Prieto et al. 1996. Pure numerics.
add_library(bid_imu
  imu_options.cc
  imu_recording.cc
  sensor_alignment.cc
  sway_measures.cc
  sway_states.cc
  synthetic_imu.cc
  tilt_fusion.cc)
find_package(Threads REQUIRED)
target_link_libraries(bid_imu PUBLIC bid_common bid_control PRIVATE Threads::Threads)
target_compile_features(bid_imu PUBLIC cxx_std_20)
