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
find_package(CLI11 CONFIG REQUIRED)

# Service layer: the method table and one adapter per core module.
add_library(bid_server_service STATIC
  service/status.cc
  service/validation.cc
  service/balance_service.cc
  service/method_table.cc
  service/service_methods.cc
  service/lookup_result.cc
  service/identification_adapter.cc
  service/identification_iterative.cc
  service/control_adapter.cc
  service/delay_adapter.cc
  service/recovery_adapter.cc
  service/strategy_adapter.cc
  service/strategy_fit_adapter.cc
  service/assess_adapter.cc
  service/assess_csv.cc)
target_link_libraries(bid_server_service PUBLIC
  bid_proto bid_storage bid_common nlohmann_json::nlohmann_json
  bid_identification bid_control bid_delay bid_recovery bid_strategy bid_imu bid_plot)

add_library(bid_server_transport STATIC
  transport/access_log.cc
  transport/auth.cc
  transport/connection_watch.cc
  transport/metrics.cc
  transport/json_reference.cc
  transport/json_fast.cc
  transport/openapi.cc
  transport/grpc_transport.cc
  transport/rest_transport.cc)
target_link_libraries(bid_server_transport PUBLIC
  bid_server_service bid_proto_json PkgConfig::HTTPLIB simdjson::simdjson OpenSSL::Crypto
  OpenSSL::SSL nlohmann_json::nlohmann_json gRPC::grpc++ gRPC::grpc++_reflection)

add_library(bid_server_app STATIC app/config.cc app/server_app.cc)
target_link_libraries(bid_server_app PUBLIC bid_server_transport PRIVATE CLI11::CLI11)

add_executable(balance-id-server app/main.cc)
target_link_libraries(balance-id-server PRIVATE bid_server_app)
