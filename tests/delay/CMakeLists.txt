bid_add_gtest(delay_test
  SOURCES
    rightmost_roots_test.cc
    root_counting_test.cc
    fastest_decay_test.cc
    separation_line_test.cc
    stability_boundary_test.cc
    sensitivity_test.cc
    decay_rate_grid_test.cc
    hessenberg_eigenvalues_test.cc
  LIBS bid_delay
  LABELS delay)
