// The table entries the service answers itself: GetCapabilities (what this
// server offers, read from the table) and ScoreCohort (a stream of any
// analysis requests, each answered by its own method's entry).
#include "server/service/balance_service.h"

namespace balance::server {

namespace pb = google::protobuf;

MethodSpec GetCapabilitiesMethod(BalanceService& service) {
  BalanceService* self = &service;
  MethodSpec m;
  m.name = "GetCapabilities";
  m.rest_path = "/v1/capabilities";
  m.rest_verb = "GET";
  m.core_module = "server";
  m.cacheable = false;
  m.request_prototype = &balance::v1::GetCapabilitiesRequest::default_instance();
  m.response_prototype = &balance::v1::Capabilities::default_instance();
  m.normalize = [](pb::Message*, const ServiceLimits&) { return Status::Ok(); };
  m.compute = [self](const pb::Message&, pb::Message* out, const CallContext&) {
    out->CopyFrom(self->Capabilities());
    return Status::Ok();
  };
  return m;
}

MethodSpec ScoreCohortMethod(BalanceService& service) {
  BalanceService* self = &service;
  MethodSpec m;
  m.name = "ScoreCohort";
  m.kind = MethodSpec::Kind::kItemStream;
  m.rest_path = CustomMethodPath(m.name);
  m.core_module = "server (each item by its own method)";
  m.cacheable = false;  // each item is cached by its own method
  m.request_prototype = &balance::v1::CohortRequest::default_instance();
  m.response_prototype = &balance::v1::CohortResult::default_instance();
  m.answer_item = [self](pb::Message* item, pb::Message* result, const CallContext& ctx) {
    self->ScoreCohortItem(static_cast<balance::v1::CohortRequest*>(item),
                          static_cast<balance::v1::CohortResult*>(result), ctx);
  };
  return m;
}

}  // namespace balance::server
