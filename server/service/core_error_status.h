// Runs a method's compute and turns the core's exceptions into the one
// error model: InvalidInput -> INVALID_ARGUMENT, NumericalFailure ->
// FAILED_PRECONDITION, each with one field violation at the request path
// the method's ArgumentMap gives for the core's argument, described by the
// core's rule. Other exceptions propagate (the service maps them).
#pragma once

#include "core/common/check.h"
#include "server/service/method.h"

namespace balance::server {

inline Status ComputeWithFieldErrors(const MethodSpec& method,
                                     const google::protobuf::Message& request,
                                     google::protobuf::Message* response,
                                     const CallContext& ctx) {
  try {
    return method.compute(request, response, ctx);
  } catch (const balance::InvalidInput& e) {
    return Status(Code::kInvalidArgument, e.what(),
                  {FieldViolation{method.arguments.ToRequestPath(e.argument(), method.primary_field),
                                  e.rule()}});
  } catch (const balance::NumericalFailure& e) {
    return Status(Code::kFailedPrecondition, e.what(),
                  {FieldViolation{method.arguments.ToRequestPath(e.argument(), method.primary_field),
                                  e.rule()}});
  }
}

}  // namespace balance::server
