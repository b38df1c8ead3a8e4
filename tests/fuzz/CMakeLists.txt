# libFuzzer targets (clang only, off by default so the README build is
# unchanged). scripts/fuzz-smoke.sh configures and builds them in their own
# directory with every object instrumented (the flags are there) and runs
# each briefly; after it, run one for longer, e.g.
#   build/fuzz/tests/fuzz/json_decode_fuzz -max_total_time=300 tests/fuzz/corpus/json_decode
# (docs/RELIABILITY.md lists every target and what the runs found).
# Each target compiles only the sources it exercises, not the service.
option(BALANCE_ID_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(NOT BALANCE_ID_FUZZ)
  # The suite's fuzz smoke: scripts/fuzz-smoke.sh builds these targets in
  # their own clang build directory and runs each for 15 s on its seeds.
  # Started first (COST) so that its build overlaps the other tests.
  find_program(BID_CLANGXX clang++)
  if(BID_CLANGXX)
    add_test(NAME fuzz_smoke
             COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz-smoke.sh ${CMAKE_BINARY_DIR}/fuzz 15)
    set_tests_properties(fuzz_smoke PROPERTIES LABELS fuzz TIMEOUT 900 COST 10000)
  else()
    message(STATUS "clang++ not found: no fuzz_smoke test (scripts/install-deps.sh installs it)")
  endif()
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BALANCE_ID_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
endif()

find_package(PkgConfig REQUIRED)
find_package(simdjson CONFIG QUIET)
if(NOT TARGET simdjson::simdjson)
  pkg_check_modules(SIMDJSON REQUIRED IMPORTED_TARGET simdjson)
  add_library(simdjson::simdjson ALIAS PkgConfig::SIMDJSON)
endif()
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

set(src ${CMAKE_SOURCE_DIR})
add_library(bid_fuzz_codec STATIC
  ${src}/server/service/status.cc
  ${src}/server/service/validation.cc
  ${src}/server/service/assess_csv.cc
  ${src}/server/transport/json_fast.cc
  ${src}/server/transport/json_reference.cc
  ${src}/proto/json/canonical_json.cc)
target_link_libraries(bid_fuzz_codec PUBLIC bid_proto simdjson::simdjson
                      nlohmann_json::nlohmann_json Eigen3::Eigen)
target_include_directories(bid_fuzz_codec PUBLIC ${src})
add_library(bid_fuzz_config STATIC ${src}/server/app/config.cc)
target_link_libraries(bid_fuzz_config PUBLIC CLI11::CLI11)
target_include_directories(bid_fuzz_config PUBLIC ${src})
add_library(bid_fuzz_client_io STATIC
  ${src}/clients/io/recording_reader.cc
  ${src}/clients/io/delimited_table.cc
  ${src}/clients/io/input_error.cc
  ${src}/clients/io/units.cc)
target_include_directories(bid_fuzz_client_io PUBLIC ${src})

add_custom_target(balance_id_fuzz)
function(bid_add_fuzzer name lib)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${lib})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(balance_id_fuzz ${name})
endfunction()
bid_add_fuzzer(json_decode_fuzz bid_fuzz_codec)
bid_add_fuzzer(protobuf_body_fuzz bid_fuzz_codec)
bid_add_fuzzer(ndjson_cohort_fuzz bid_fuzz_codec)
bid_add_fuzzer(assess_csv_fuzz bid_fuzz_codec)
bid_add_fuzzer(recording_text_fuzz bid_fuzz_client_io)
bid_add_fuzzer(server_flags_fuzz bid_fuzz_config)
