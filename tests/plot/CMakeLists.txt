# bid_plot: ticks, layout rules, label placement, heat maps and figures, and
# the delayed-PD stability chart.
bid_add_gtest(plot_test
  SOURCES chart_test.cc label_layout_test.cc figure_test.cc stability_chart_test.cc
  LIBS bid_plot
  LABELS plot)
