// gRPC implementation of BalanceClient: one generic unary call for every
// method (the protobuf serialization traits accept any Message).
#include <grpcpp/grpcpp.h>
#include <grpcpp/impl/codegen/client_unary_call.h>
#include <grpcpp/impl/codegen/proto_utils.h>

#include <chrono>
#include <map>

#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"
#include "clients/transport/balance_client.h"
#include "clients/transport/grpc_channel.h"
#include "clients/transport/methods.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace balance::clients {
namespace {

class GrpcBalanceClient final : public BalanceClient {
 public:
  explicit GrpcBalanceClient(const ConnectionOptions& options)
      : options_(options), channel_(MakeGrpcChannel(options)) {}

  CallStatus Call(const std::string& method, const google::protobuf::Message& request,
                  google::protobuf::Message* response) override {
    if (FindMethod(method) == nullptr) {
      CallStatus status;
      status.code = "UNIMPLEMENTED";
      status.message = "unknown method " + method;
      return status;
    }
    // RpcMethod keeps the pointer: the path strings live as long as the client.
    auto [it, inserted] = paths_.try_emplace(method, "/balance.v1.BalanceService/" + method);
    const grpc::internal::RpcMethod rpc(it->second.c_str(), grpc::internal::RpcMethod::NORMAL_RPC);
    grpc::ClientContext context;
    PrepareGrpcContext(options_, options_.timeout_s, &context);
    const grpc::Status status =
        grpc::internal::BlockingUnaryCall<google::protobuf::Message, google::protobuf::Message>(
            channel_.get(), rpc, &context, request, response);
    return Convert(status);
  }

  std::string Describe() const override { return "gRPC " + options_.grpc_target; }

 private:
  const ConnectionOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::map<std::string, std::string> paths_;
};

}  // namespace

void PrepareGrpcContext(const ConnectionOptions& options, double timeout_s,
                        grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000)));
  if (!options.token.empty()) context->AddMetadata("authorization", "Bearer " + options.token);
}

std::shared_ptr<grpc::Channel> MakeGrpcChannel(const ConnectionOptions& options) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(options.max_message_bytes);
  arguments.SetMaxSendMessageSize(options.max_message_bytes);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options.ca_cert_file.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadWholeFile(options.ca_cert_file);
    credentials = grpc::SslCredentials(ssl);
  }
  return grpc::CreateCustomChannel(options.grpc_target, credentials, arguments);
}

CallStatus Convert(const grpc::Status& status) {
  CallStatus result;
  result.ok = status.ok();
  result.code = CodeName(status.error_code());
  result.message = status.error_message();
  // gRPC reports a failed connection as UNAVAILABLE with no details.
  result.unreachable = status.error_code() == grpc::UNAVAILABLE && status.error_details().empty();
  google::rpc::Status details;
  if (!status.error_details().empty() && details.ParseFromString(status.error_details())) {
    for (const auto& any : details.details()) {
      google::rpc::BadRequest bad;
      if (any.UnpackTo(&bad)) {
        for (const auto& v : bad.field_violations()) {
          result.field_violations.emplace_back(v.field(), v.description());
        }
      }
    }
  }
  return result;
}

std::string CodeName(int code) {
  static const char* kNames[] = {
      "OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED", "NOT_FOUND",
      "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
      "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS",
      "UNAUTHENTICATED"};
  return code >= 0 && code <= 16 ? kNames[code] : "UNKNOWN";
}

std::unique_ptr<BalanceClient> MakeGrpcClient(const ConnectionOptions& options) {
  return std::make_unique<GrpcBalanceClient>(options);
}

}  // namespace balance::clients
