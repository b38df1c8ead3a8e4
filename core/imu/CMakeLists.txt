# bid_imu: body-worn IMU recordings to sway states (alignment, gyro bias,
# complementary-filter tilt), synthetic IMUs on the core/control pendulums,
# and the classical sway measures of Prieto et al. 1996. Pure numerics.
add_library(bid_imu
  accelerometer_tilt.cc
  imu_options.cc
  imu_recording.cc
  sensor_alignment.cc
  sway_measures.cc
  sway_states.cc
  synthetic_imu.cc
  tilt_fusion.cc)
# -fno-trapping-math lets GCC if-convert the arctangent's selects and
# vectorise it (the file sets no floating-point flags and reads none);
# -ffp-contract=off keeps its per-ISA clones bit-identical (no FMA fusing).
set_source_files_properties(accelerometer_tilt.cc PROPERTIES
  COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off" SKIP_PRECOMPILE_HEADERS ON)
find_package(Threads REQUIRED)
target_link_libraries(bid_imu PUBLIC bid_common bid_control PRIVATE Threads::Threads)
target_compile_features(bid_imu PUBLIC cxx_std_20)
