// ScoreCohort over REST: one POST /v1:scoreCohort per batch, the items as
// NDJSON lines of canonical proto3 JSON (the only body that route takes),
// one CohortResult line back per item, in order. Batches keep a request
// body bounded and let a proxy that buffers bodies (nginx's default) pass
// the stream; parallel batches come from one RestCohortClient per thread.
#pragma once

#include <memory>
#include <vector>

#include "balance/v1/balance.pb.h"
#include "clients/transport/balance_client.h"

namespace balance::clients {

class RestCohortClient {
 public:
  explicit RestCohortClient(const ConnectionOptions& options);
  ~RestCohortClient();
  RestCohortClient(const RestCohortClient&) = delete;
  RestCohortClient& operator=(const RestCohortClient&) = delete;

  /// Sends `items` as one NDJSON body. On HTTP 200 fills `results` with
  /// every result line the server wrote (an item without a line was not
  /// scored: the caller retries it) and returns ok; otherwise the status
  /// of the failed call (UNAVAILABLE when unreachable or 502/503/504).
  CallStatus Score(const std::vector<v1::CohortRequest>& items, std::vector<v1::CohortResult>* results);

 private:
  struct Http;
  std::unique_ptr<Http> http_;
};

}  // namespace balance::clients
