// Reference JSON decoder/encoder: protobuf's own proto3 JSON mapping.
#include <google/protobuf/util/json_util.h>

#include "server/transport/json_codec.h"

namespace balance::server {

Status DecodeJsonReference(std::string_view body,
                           google::protobuf::Message* out) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(body.data(), body.size()), out, options);
  if (!status.ok()) {
    return Status(Code::kInvalidArgument,
                  "request body is not valid proto3 JSON for " +
                      out->GetDescriptor()->full_name() + ": " +
                      std::string(status.message()),
                  {FieldViolation{"body", "must be valid proto3 JSON"}});
  }
  return Status::Ok();
}

std::string EncodeJsonReference(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = false;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

}  // namespace balance::server
