// REST implementation of BalanceClient (cpp-httplib): POST <route> with a
// binary protobuf body by default, or canonical proto3 JSON; errors are the
// AIP-193 body {"error": {code, message, status, details}}.
#include <google/protobuf/util/json_util.h>

#include "clients/transport/balance_client.h"
#include "clients/transport/methods.h"
#include "clients/transport/rest_http.h"
#include "proto/json/canonical_json.h"

namespace balance::clients {
namespace {

namespace pbutil = google::protobuf::util;

class RestBalanceClient final : public BalanceClient {
 public:
  explicit RestBalanceClient(const ConnectionOptions& options)
      : options_(options), client_(options.rest_url) {
    ConfigureRestClient(options, &client_);
  }

  CallStatus Call(const std::string& method, const google::protobuf::Message& request,
                  google::protobuf::Message* response) override {
    const MethodRoute* route = FindMethod(method);
    if (route == nullptr) {
      CallStatus status;
      status.code = "UNIMPLEMENTED";
      status.message = "unknown method " + method;
      return status;
    }
    const httplib::Headers headers = {{"Accept", Accept()}};
    if (route->rest_get) return Decode(client_.Get(route->rest_path, headers), response);
    const std::string body =
        options_.rest_json ? EncodeCanonicalJson(request) : request.SerializeAsString();
    return Decode(client_.Post(route->rest_path, headers, body, Accept()), response);
  }

  std::string Describe() const override { return "REST " + options_.rest_url; }

 private:
  std::string Accept() const {
    return options_.rest_json ? "application/json" : "application/x-protobuf";
  }

  CallStatus Decode(const httplib::Result& result, google::protobuf::Message* response) const {
    if (!result || result->status != 200) return StatusOfFailedRestCall(result);
    CallStatus status;
    const std::string type = result->get_header_value("Content-Type");
    bool parsed = false;
    if (type.find("json") != std::string::npos) {
      pbutil::JsonParseOptions parse;
      parse.ignore_unknown_fields = true;  // tolerate newer servers
      parsed = pbutil::JsonStringToMessage(result->body, response, parse).ok();
    } else {
      parsed = response->ParseFromString(result->body);
    }
    status.ok = parsed;
    status.code = parsed ? "OK" : "INTERNAL";
    if (!parsed) status.message = "cannot decode the response body";
    return status;
  }

  const ConnectionOptions options_;
  mutable httplib::Client client_;
};

}  // namespace

std::unique_ptr<BalanceClient> MakeRestClient(const ConnectionOptions& options) {
  return std::make_unique<RestBalanceClient>(options);
}

}  // namespace balance::clients
