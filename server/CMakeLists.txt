# balance-id-server: one service layer (server/service) behind two
# transports (server/transport), assembled in server/app.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(simdjson CONFIG QUIET)
if(NOT TARGET simdjson::simdjson)
  pkg_check_modules(SIMDJSON REQUIRED IMPORTED_TARGET simdjson)
  add_library(simdjson::simdjson ALIAS PkgConfig::SIMDJSON)
endif()
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# Service layer + one adapter per core module. A module that is not (yet)
# in the build is compiled out and its methods answer UNIMPLEMENTED.
add_library(bid_server_service STATIC
  service/status.cc
  service/validation.cc
  service/balance_service.cc
  service/lookup_result.cc
  service/identification_adapter.cc
  service/control_adapter.cc
  service/delay_adapter.cc
  service/recovery_adapter.cc
  service/strategy_adapter.cc
  service/strategy_fit_adapter.cc)
target_link_libraries(bid_server_service PUBLIC bid_proto bid_storage bid_common)
# Modules whose adapters are wired; the others are compiled out until their
# adapter lands (so a half-written module never breaks the server build).
set(BID_SERVER_WIRED_MODULES "identification;control;delay;recovery;strategy" CACHE STRING
  "Core modules the server adapters are compiled against")
foreach(module identification control delay recovery strategy)
  string(TOUPPER ${module} upper)
  list(FIND BID_SERVER_WIRED_MODULES ${module} wired)
  if(TARGET bid_${module} AND NOT wired EQUAL -1)
    target_link_libraries(bid_server_service PUBLIC bid_${module})
    target_compile_definitions(bid_server_service PRIVATE BID_HAVE_${upper}=1)
  else()
    target_compile_definitions(bid_server_service PRIVATE BID_HAVE_${upper}=0)
  endif()
endforeach()

add_library(bid_server_transport STATIC
  transport/access_log.cc
  transport/auth.cc
  transport/metrics.cc
  transport/json_reference.cc
  transport/json_fast.cc
  transport/json_encode.cc
  transport/openapi.cc
  transport/grpc_transport.cc
  transport/rest_transport.cc)
target_link_libraries(bid_server_transport PUBLIC
  bid_server_service PkgConfig::HTTPLIB simdjson::simdjson OpenSSL::Crypto
  OpenSSL::SSL nlohmann_json::nlohmann_json gRPC::grpc++ gRPC::grpc++_reflection)

add_library(bid_server_app STATIC app/config.cc app/server_app.cc)
target_link_libraries(bid_server_app PUBLIC bid_server_transport)

add_executable(balance-id-server app/main.cc)
target_link_libraries(balance-id-server PRIVATE bid_server_app)
