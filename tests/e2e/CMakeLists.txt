# End-to-end tests of balance-id-server: real gRPC + HTTP on loopback port 0,
# a real SQLite cache in a temp dir, the real binary for signal handling.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# Client stubs for grpc.health.v1 (the server side is upb inside libgrpc++,
# so compiling these C++ messages does not clash) and headers for
# grpc.reflection.v1alpha (messages and stub live in libgrpc++_reflection,
# generated from src/proto/grpc/reflection/v1alpha/reflection.proto, so only
# the headers are generated, from a copy at that path).
set(e2e_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(grpc_proto_root /usr/share/grpc-proto)
set(health_srcs ${e2e_gen}/grpc/health/v1/health.pb.cc ${e2e_gen}/grpc/health/v1/health.grpc.pb.cc)
set(reflection_dir ${e2e_gen}/src/proto/grpc/reflection/v1alpha)
add_custom_command(
  OUTPUT ${health_srcs} ${reflection_dir}/reflection.pb.h ${reflection_dir}/reflection.grpc.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${e2e_gen}/src/proto/grpc/reflection/v1alpha
  COMMAND ${CMAKE_COMMAND} -E make_directory ${e2e_gen}/protos/src/proto/grpc/reflection/v1alpha
  COMMAND ${CMAKE_COMMAND} -E copy ${grpc_proto_root}/grpc/reflection/v1alpha/reflection.proto
          ${e2e_gen}/protos/src/proto/grpc/reflection/v1alpha/reflection.proto
  COMMAND protobuf::protoc -I ${grpc_proto_root} --cpp_out=${e2e_gen} --grpc_out=${e2e_gen}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          grpc/health/v1/health.proto
  COMMAND protobuf::protoc -I ${e2e_gen}/protos --cpp_out=${e2e_gen} --grpc_out=${e2e_gen}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          src/proto/grpc/reflection/v1alpha/reflection.proto
  DEPENDS ${grpc_proto_root}/grpc/health/v1/health.proto
  COMMENT "Generating grpc.health.v1 / reflection client code for tests"
  VERBATIM)

bid_add_gtest(server_e2e_test
  SOURCES
    test_server.cc
    identify_e2e_test.cc
    errors_e2e_test.cc
    ops_e2e_test.cc
    json_codec_test.cc
    service_table_e2e_test.cc
    assess_e2e_test.cc
    iterative_e2e_test.cc
    methods_e2e_test.cc
    recovery_strategy_e2e_test.cc
    strategy_e2e_test.cc
    cache_faults_e2e_test.cc
    core_errors_e2e_test.cc
    raw_clients.cc
    bad_input_cases.cc
    bad_input_corpus_test.cc
    config_flags_test.cc
    cancellation_e2e_test.cc
    ${health_srcs}
    ${reflection_dir}/reflection.pb.h
  # bid_recovery / bid_strategy directly: the tests simulate recoveries and
  # check Kuo identities themselves.
  LIBS bid_server_app bid_recovery bid_strategy bid_imu bid_control bid_identification
       gRPC::grpc++_reflection
  LABELS e2e)
if(TARGET server_e2e_test)
  target_include_directories(server_e2e_test PRIVATE ${e2e_gen})
  target_compile_definitions(server_e2e_test PRIVATE
    BID_SERVER_BINARY="$<TARGET_FILE:balance-id-server>"
    BALANCE_ID_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
  add_dependencies(server_e2e_test balance-id-server)
  set_source_files_properties(${health_srcs} PROPERTIES COMPILE_OPTIONS -w)
  # Smaller unity units: one unit of all files was a ~2-minute serial tail
  # at the end of a cold build on two cores.
  set_target_properties(server_e2e_test PROPERTIES UNITY_BUILD_BATCH_SIZE 5)
endif()
