# bid_plot: the one SVG figure writer (charts, heat maps, multi-panel figures,
# the delayed-PD stability chart). Pure functions, data in, SVG text out: no
# I/O, no protobuf or JSON, so the server, the reports and the reproduction
# tool all draw with it.
add_library(bid_plot STATIC
  svg_text.cc
  label_layout.cc
  chart.cc
  heatmap.cc
  figure.cc
  stability_chart.cc
)
target_include_directories(bid_plot PUBLIC ${PROJECT_SOURCE_DIR})
