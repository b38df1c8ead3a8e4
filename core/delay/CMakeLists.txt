# bid_delay: stability analysis of eq. (3) of Zelei et al. (2021).
add_library(bid_delay
  characteristic_function.cc
  collocation.cc
  decay_rate_grid.cc
  fastest_decay.cc
  hessenberg_eigenvalues.cc
  plant.cc
  rightmost_roots.cc
  root_counting.cc
  root_polishing.cc
  sensitivity.cc
  separation_line.cc
  stability_boundary.cc
)
find_package(Threads REQUIRED)
target_link_libraries(bid_delay PUBLIC bid_common PRIVATE quadmath Threads::Threads)
