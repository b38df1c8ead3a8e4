#include "clients/transport/rest_cohort.h"

#include <google/protobuf/util/json_util.h>

#include <string_view>

#include "clients/transport/rest_http.h"
#include "proto/json/canonical_json.h"

namespace balance::clients {

namespace pbutil = google::protobuf::util;

struct RestCohortClient::Http {
  explicit Http(const ConnectionOptions& options) : client(options.rest_url) {
    ConfigureRestClient(options, &client);
  }
  httplib::Client client;
};

RestCohortClient::RestCohortClient(const ConnectionOptions& options)
    : http_(std::make_unique<Http>(options)) {}

RestCohortClient::~RestCohortClient() = default;

CallStatus RestCohortClient::Score(const std::vector<v1::CohortRequest>& items,
                                   std::vector<v1::CohortResult>* results) {
  results->clear();
  CallStatus status;
  std::string body;
  for (const v1::CohortRequest& item : items) {
    body += EncodeCanonicalJson(item);
    body.push_back('\n');
  }
  const httplib::Headers headers = {{"Accept", "application/x-ndjson"}};
  const httplib::Result answer =
      http_->client.Post("/v1:scoreCohort", headers, body, "application/x-ndjson");
  if (!answer || answer->status != 200) return StatusOfFailedRestCall(answer);
  pbutil::JsonParseOptions parse;
  parse.ignore_unknown_fields = true;  // tolerate newer servers
  std::string_view rest = answer->body;
  while (!rest.empty()) {
    const size_t end = rest.find('\n');
    const std::string_view text = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    if (text.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    v1::CohortResult result;
    if (!pbutil::JsonStringToMessage(std::string(text), &result, parse).ok()) {
      status.code = "INTERNAL";
      status.message = "cannot decode a ScoreCohort result line";
      return status;
    }
    results->push_back(std::move(result));
  }
  status.ok = true;
  status.code = "OK";
  return status;
}

}  // namespace balance::clients
