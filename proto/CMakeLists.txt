# bid_proto: generated C++ messages + gRPC stubs of proto/balance/v1 and the
# google.rpc error messages, in ONE library (generated TUs are heavy).
# Include as "balance/v1/balance.pb.h" / "balance/v1/balance.grpc.pb.h".
# Also writes ${CMAKE_CURRENT_BINARY_DIR}/balance_v1.protoset (a
# FileDescriptorSet with imports) for grpcurl -protoset and other tools.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

set(BID_PROTO_FILES
  google/rpc/status.proto
  google/rpc/error_details.proto
  balance/v1/common.proto
  balance/v1/assess.proto
  balance/v1/control.proto
  balance/v1/delay.proto
  balance/v1/identification.proto
  balance/v1/strategy.proto
  balance/v1/balance.proto)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR})
set(gen_srcs)
set(proto_abs)
foreach(f ${BID_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" base ${f})
  list(APPEND gen_srcs ${gen_dir}/${base}.pb.cc ${gen_dir}/${base}.pb.h)
  list(APPEND proto_abs ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
set(grpc_srcs ${gen_dir}/balance/v1/balance.grpc.pb.cc
              ${gen_dir}/balance/v1/balance.grpc.pb.h)
set(BID_PROTOSET ${gen_dir}/balance_v1.protoset)

add_custom_command(
  OUTPUT ${gen_srcs} ${grpc_srcs} ${BID_PROTOSET}
  COMMAND protobuf::protoc
    -I ${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${gen_dir}
    --descriptor_set_out=${BID_PROTOSET} --include_imports --include_source_info
    ${BID_PROTO_FILES}
  COMMAND protobuf::protoc
    -I ${CMAKE_CURRENT_SOURCE_DIR}
    --grpc_out=${gen_dir}
    --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
    balance/v1/balance.proto
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${proto_abs}
  COMMENT "Generating balance.v1 protobuf/gRPC code"
  VERBATIM)

add_library(bid_proto STATIC ${gen_srcs} ${grpc_srcs})
target_include_directories(bid_proto PUBLIC ${gen_dir})
target_link_libraries(bid_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# protoc gives every generated file the same file-scope tables (schemas,
# file_default_instances), so they cannot share a unity translation unit.
set_target_properties(bid_proto PROPERTIES POSITION_INDEPENDENT_CODE ON UNITY_BUILD OFF)
# Generated code is not ours to lint.
target_compile_options(bid_proto PRIVATE -w)
add_custom_target(bid_protoset DEPENDS ${BID_PROTOSET})
set(BID_PROTOSET ${BID_PROTOSET} CACHE INTERNAL "balance.v1 descriptor set")
set(BID_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "proto sources")

# bid_proto_json: the canonical proto3 JSON encoder (json/canonical_json.h)
# the REST server and the clients share.
add_library(bid_proto_json STATIC json/canonical_json.cc)
target_include_directories(bid_proto_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_proto_json PUBLIC protobuf::libprotobuf)
target_compile_features(bid_proto_json PUBLIC cxx_std_20)
