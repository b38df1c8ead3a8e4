// gRPC plumbing shared by unary calls and the ScoreCohort stream.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>

#include "clients/transport/balance_client.h"

namespace balance::clients {

/// Channel with the message-size limits and TLS of options. Throws
/// InputError when the CA file cannot be read.
std::shared_ptr<grpc::Channel> MakeGrpcChannel(const ConnectionOptions& options);
/// Sets a deadline of timeout_s and the bearer token on a call.
void PrepareGrpcContext(const ConnectionOptions& options, double timeout_s,
                        grpc::ClientContext* context);
/// grpc::Status (with google.rpc.Status details) -> CallStatus.
CallStatus Convert(const grpc::Status& status);

}  // namespace balance::clients
