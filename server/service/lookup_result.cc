// LookupResult: a cached result fetched by the cache_key an earlier
// response carried, so a client (a clinician's dashboard, a batch re-run)
// need not resend megabytes of samples. Served by the service itself, like
// GetCapabilities; never computes anything.
#include <cctype>

#include "server/service/balance_service.h"
#include "server/service/validation.h"

namespace balance::server {
namespace {

namespace pb = google::protobuf;
using balance::v1::CohortResult;
using balance::v1::LookupResultRequest;

// The CohortResult field that holds `method`'s response type, or null.
const pb::FieldDescriptor* ResultField(const MethodSpec& method) {
  const pb::OneofDescriptor* oneof = CohortResult::descriptor()->FindOneofByName("result");
  for (int k = 0; k < oneof->field_count(); ++k) {
    if (oneof->field(k)->message_type() == method.response_prototype->GetDescriptor()) {
      return oneof->field(k);
    }
  }
  return nullptr;
}

bool IsLowerHexKey(const std::string& key) {
  if (key.size() != 32) return false;  // XXH3-128 in hex
  for (unsigned char c : key) {
    if (!std::isdigit(c) && (c < 'a' || c > 'f')) return false;
  }
  return true;
}

}  // namespace

MethodSpec LookupResultMethod(BalanceService& service) {
  BalanceService* self = &service;
  MethodSpec spec;
  spec.name = "LookupResult";
  spec.rest_path = CustomMethodPath(spec.name);
  spec.core_module = "server (the result cache)";
  spec.cacheable = false;
  spec.primary_field = "cache_key";
  spec.request_prototype = &LookupResultRequest::default_instance();
  spec.response_prototype = &CohortResult::default_instance();
  spec.normalize = [self](pb::Message* message, const ServiceLimits&) {
    const auto& r = static_cast<const LookupResultRequest&>(*message);
    Violations v;
    const MethodSpec* method = self->FindMethod(r.method());
    if (method == nullptr || !method->cacheable || ResultField(*method) == nullptr) {
      v.Add("method", "must name a method whose results are cached, e.g. IdentifySystem");
    }
    if (!IsLowerHexKey(r.cache_key())) {
      v.Add("cache_key", "must be the 32 lower-case hex digits of ResponseMetadata.cache_key");
    }
    return v.ToStatus();
  };
  spec.compute = [self](const pb::Message& message, pb::Message* out, const CallContext&) {
    const auto& r = static_cast<const LookupResultRequest&>(message);
    if (!self->cache_enabled()) {
      return Status(Code::kFailedPrecondition,
                    "the result cache is disabled on this server (--no-cache)");
    }
    const MethodSpec& method = *self->FindMethod(r.method());
    const pb::FieldDescriptor* field = ResultField(method);
    pb::Message* response = out->GetReflection()->MutableMessage(out, field);
    const std::optional<std::string> bytes = self->cache().Get(r.cache_key());
    if (!bytes || !DecodeCachedResponse(method.name, *bytes, response)) {
      out->Clear();
      return Status(Code::kNotFound,
                    "no cached " + method.name +
                        " result under this key (never computed here, evicted, "
                        "expired, or from another algorithm version)",
                    {FieldViolation{"cache_key", "not in the cache"}});
    }
    self->mutable_cache_counters().hits++;
    if (balance::v1::ResponseMetadata* md = MutableResponseMetadata(response)) {
      md->set_cache(balance::v1::CACHE_STATUS_HIT);
      md->set_cache_key(r.cache_key());
    }
    return Status::Ok();
  };
  return spec;
}

}  // namespace balance::server
