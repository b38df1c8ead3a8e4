# Libraries behind the `reproduce` tool, shared by bench/reproduction and
# tests/reproduction (included from both; defined once).
if(TARGET bid_reproduction)
  return()
endif()
set(_bid_repro_dir ${PROJECT_SOURCE_DIR}/bench/reproduction)

# File output only (no numerics): CSV tables; the SVG figures come from bid_plot.
add_library(bid_reproduction_io STATIC
  ${_bid_repro_dir}/csv_table.cc
)
target_link_libraries(bid_reproduction_io PUBLIC bid_common bid_plot)

# Experiment definitions of Lee, Zhang & Hogan 2021 on top of the cores.
add_library(bid_reproduction STATIC
  ${_bid_repro_dir}/core_bridge.cc
  ${_bid_repro_dir}/estimator_comparison.cc
  ${_bid_repro_dir}/estimator_report.cc
  ${_bid_repro_dir}/experiments.cc
  ${_bid_repro_dir}/figures.cc
  ${_bid_repro_dir}/report.cc
)
find_package(Threads REQUIRED)
target_link_libraries(bid_reproduction
  PUBLIC bid_reproduction_io bid_identification bid_control Threads::Threads)
