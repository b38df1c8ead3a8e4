find_package(benchmark REQUIRED)

# Google Benchmark suite: rightmost root per point, gamma_1 grid, baselines.
add_executable(bench_delay_roots roots_benchmark.cc)
target_link_libraries(bench_delay_roots PRIVATE bid_delay benchmark::benchmark)

# Reproduction tool: Fig. 4 numbers for subject 9 and an SVG stability chart.
add_executable(bench_delay_chart chart_tool.cc)
target_link_libraries(bench_delay_chart PRIVATE bid_delay bid_plot)
