include(${PROJECT_SOURCE_DIR}/bench/reproduction/reproduction_lib.cmake)

# The CSV writer: fast, no numerics (the SVG figures: tests/plot).
bid_add_gtest(reproduction_io_test
  SOURCES csv_table_test.cc
  LIBS bid_reproduction_io
  LABELS reproduction)

# Monte-Carlo acceptance tests of the DIP reproduction (Figs. 4-5) and the
# scalar system (Fig. 1); sized to run in well under 90 s on one core.
bid_add_gtest(reproduction_acceptance_test
  SOURCES dip_acceptance_test.cc scalar_acceptance_test.cc metrics_test.cc figures_test.cc
  LIBS bid_reproduction
  LABELS reproduction)
