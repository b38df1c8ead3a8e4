# balance-id: one command-line client for every method (clients/cli), over
# gRPC stubs from bid_proto or REST via cpp-httplib; of core/ only bid_imu (the local `imu` preview)
# and bid_plot (the report's SVG figures).
# Library bid_clients holds everything but main(), for the tests and benches.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

# Subcommands are cli/cmd_*.cc (listed in cli/commands.def).
file(GLOB bid_client_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_*.cc)
add_library(bid_clients STATIC
  io/atomic_file.cc
  io/csv_writer.cc
  io/delimited_table.cc
  io/input_error.cc
  io/recording_reader.cc
  io/units.cc
  transport/grpc_client.cc
  transport/methods.cc
  transport/rest_client.cc
  transport/rest_cohort.cc
  transport/rest_http.cc
  transport/retrying_client.cc
  requests/identify_request.cc
  requests/push_request.cc
  report/assess_request.cc
  report/assess_table.cc
  report/imu_preview.cc
  report/html_report.cc
  report/push_analysis.cc
  cohort/journal.cc
  cohort/manifest.cc
  cohort/progress.cc
  cohort/runner.cc
  cohort/summary.cc
  cli/commands.cc
  cli/flag_checks.cc
  cli/output.cc
  cli/recording_flags.cc
  ${bid_client_commands})
# httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen headers that
# a later file of a shared unity translation unit includes.
set_source_files_properties(transport/rest_client.cc transport/rest_cohort.cc transport/rest_http.cc
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

target_include_directories(bid_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_clients PUBLIC bid_proto bid_proto_json gRPC::grpc++ CLI11::CLI11
  PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

add_executable(balance-id cli/main.cc)
target_link_libraries(balance-id PRIVATE bid_clients)
# `balance-id imu` previews the IMU ingest locally: the one core/ dependency.
target_link_libraries(bid_clients PUBLIC bid_imu)
# The report's figures: the one SVG writer (pure text, no I/O).
target_link_libraries(bid_clients PUBLIC bid_plot)
