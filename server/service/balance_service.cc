#include "server/service/balance_service.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/reflection.h>
#include <google/protobuf/repeated_field.h>

#include <algorithm>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "core/common/check.h"
#include "server/service/core_error_status.h"
#include "server/service/method_table.h"
#include "server/service/version.h"
#include "storage/content_hash.h"

namespace balance::server {
namespace {

namespace pb = google::protobuf;
using balance::v1::CacheStatus;
using balance::v1::ResponseMetadata;

// Every analysis request has `RequestOptions options = 15` and every
// response `ResponseMetadata metadata = 15` (see proto/balance/v1).
balance::v1::RequestOptions* MutableOptions(pb::Message* request) {
  const pb::FieldDescriptor* f =
      request->GetDescriptor()->FindFieldByName("options");
  if (f == nullptr || f->message_type() !=
                          balance::v1::RequestOptions::descriptor()) {
    return nullptr;
  }
  return static_cast<balance::v1::RequestOptions*>(
      request->GetReflection()->MutableMessage(request, f));
}


// -0.0 becomes +0.0 in every double and float field, nested messages
// included: the JSON decoder reads "-0" as the integer 0 while the binary
// path keeps the sign, and both must be one request with one cache key and
// one result. x + 0 is +0 for both zeros and x for every other value (in
// the default rounding mode), and the loop vectorises.
template <class T>
void ClearSignedZeros(pb::RepeatedField<T>* values) {
  for (T& x : *values) x += T(0);
}

void CanonicalizeSignedZeros(pb::Message* message, int depth = 0) {
  if (depth > 64) return;  // bounded like the decoders' nesting limit
  const pb::Reflection* r = message->GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  r->ListFields(*message, &fields);
  for (const pb::FieldDescriptor* f : fields) {
    switch (f->cpp_type()) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        if (f->is_repeated()) {
          ClearSignedZeros(r->MutableRepeatedField<double>(message, f));
        } else if (r->GetDouble(*message, f) == 0) {
          r->SetDouble(message, f, 0.0);
        }
        break;
      case pb::FieldDescriptor::CPPTYPE_FLOAT:
        if (f->is_repeated()) {
          ClearSignedZeros(r->MutableRepeatedField<float>(message, f));
        } else if (r->GetFloat(*message, f) == 0) {
          r->SetFloat(message, f, 0.0f);
        }
        break;
#pragma GCC diagnostic pop
      case pb::FieldDescriptor::CPPTYPE_MESSAGE:
        if (f->is_map()) break;
        if (f->is_repeated()) {
          for (int i = 0; i < r->FieldSize(*message, f); ++i) {
            CanonicalizeSignedZeros(r->MutableRepeatedMessage(message, f, i), depth + 1);
          }
        } else {
          CanonicalizeSignedZeros(r->MutableMessage(message, f), depth + 1);
        }
        break;
      default:
        break;
    }
  }
}

// A ZeroCopyOutputStream that feeds the key hasher in blocks of at most
// 64 KiB (sized to the message, uninitialized: small requests stay cheap).
class HashingOutputStream final : public pb::io::ZeroCopyOutputStream {
 public:
  HashingOutputStream(balance::storage::Xxh3Hasher* hasher, size_t message_bytes)
      : hasher_(hasher),
        capacity_(std::clamp<size_t>(message_bytes, 64, 64 * 1024)),
        buffer_(new char[capacity_]) {}
  ~HashingOutputStream() override { Flush(); }

  bool Next(void** data, int* size) override {
    Flush();
    used_ = capacity_;
    *data = buffer_.get();
    *size = static_cast<int>(capacity_);
    return true;
  }
  void BackUp(int count) override { used_ -= static_cast<size_t>(count); }
  int64_t ByteCount() const override {
    return static_cast<int64_t>(flushed_ + used_);
  }

 private:
  void Flush() {
    hasher_->Update(std::string_view(buffer_.get(), used_));
    flushed_ += used_;
    used_ = 0;
  }
  balance::storage::Xxh3Hasher* hasher_;
  size_t capacity_;
  std::unique_ptr<char[]> buffer_;
  size_t used_ = 0;
  size_t flushed_ = 0;
};

uint32_t DefaultConcurrency() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 2 : n;
}

}  // namespace

ResponseMetadata* MutableResponseMetadata(pb::Message* response) {
  const pb::FieldDescriptor* f =
      response->GetDescriptor()->FindFieldByName("metadata");
  if (f == nullptr || f->message_type() != ResponseMetadata::descriptor()) {
    return nullptr;
  }
  return static_cast<ResponseMetadata*>(
      response->GetReflection()->MutableMessage(response, f));
}

std::string EncodeCachedResponse(const std::string& method,
                                 const pb::Message& response) {
  std::string stored = method;
  stored.push_back('\n');
  response.AppendToString(&stored);
  return stored;
}

bool DecodeCachedResponse(const std::string& method, std::string_view stored,
                          pb::Message* response) {
  if (stored.size() <= method.size() || stored.compare(0, method.size(), method) != 0 ||
      stored[method.size()] != '\n') {
    return false;
  }
  stored.remove_prefix(method.size() + 1);
  return response->ParseFromArray(stored.data(), static_cast<int>(stored.size()));
}

BalanceService::BalanceService(
    ServiceLimits limits, std::shared_ptr<balance::storage::ResultCache> cache,
    bool cache_enabled)
    : limits_([&] {
        if (limits.max_concurrent == 0) limits.max_concurrent = DefaultConcurrency();
        if (limits.max_queued == 0) limits.max_queued = 8 * limits.max_concurrent;
        return limits;
      }()),
      cache_(cache ? std::move(cache) : balance::storage::MakeDisabledCache()),
      cache_enabled_(cache_enabled),
      limiter_(limits_.max_concurrent, limits_.max_queued) {
  methods_ = MethodTable(*this);
}

const MethodSpec* BalanceService::FindMethod(std::string_view name) const {
  for (const MethodSpec& m : methods_) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const MethodSpec* BalanceService::FindRestRoute(std::string_view verb,
                                                std::string_view path) const {
  for (const MethodSpec& m : methods_) {
    if (m.rest_path == path && m.rest_verb == verb) return &m;
  }
  return nullptr;
}

std::string BalanceService::CacheKey(const MethodSpec& method,
                                     const pb::Message& normalized) const {
  // XXH3-128 of the deterministic binary serialization of the parsed
  // message: independent of JSON vs binary input and of field order on the
  // wire (why not a cryptographic hash: docs/storage.md, "Cache keys"). The
  // serializer writes straight into the hasher (HashingOutputStream), so a
  // 1.4 MB request is not copied into a buffer first.
  balance::storage::Xxh3Hasher hasher;
  hasher.Update(kAlgorithmVersion);
  hasher.Update("\n");
  hasher.Update(method.name);
  hasher.Update("\n");
  // SerializeWithCachedSizes needs the sizes ByteSizeLong computes.
  const size_t message_bytes = normalized.ByteSizeLong();
  {
    HashingOutputStream sink(&hasher, message_bytes);
    pb::io::CodedOutputStream coded(&sink);
    coded.SetSerializationDeterministic(true);
    normalized.SerializeWithCachedSizes(&coded);
  }
  return balance::storage::ToHex(hasher.Finish());
}

Status BalanceService::Compute(const MethodSpec& method,
                               const pb::Message& request,
                               pb::Message* response, const CallContext& ctx) {
  switch (limiter_.Acquire(ctx.cancelled)) {
    case ConcurrencyLimiter::Result::kSaturated:
      return Status(Code::kResourceExhausted,
                    "server is at its concurrency limit (" +
                        std::to_string(limits_.max_concurrent) + " running, " +
                        std::to_string(limits_.max_queued) +
                        " queued); retry with backoff");
    case ConcurrencyLimiter::Result::kCancelled:
      return Status(Code::kCancelled, "call cancelled while queued");
    case ConcurrencyLimiter::Result::kAcquired:
      break;
  }
  struct Release {
    ConcurrencyLimiter* l;
    ~Release() { l->Release(); }
  } release{&limiter_};
  try {
    Status s = ComputeWithFieldErrors(method, request, response, ctx);
    if (s.ok() && ctx.IsCancelled()) {
      return Status(Code::kCancelled, "call cancelled or deadline exceeded");
    }
    return s;
  } catch (const std::bad_alloc&) {
    return Status(Code::kResourceExhausted, "out of memory for this request");
  } catch (const std::exception&) {
    return Status(Code::kInternal, "internal error (request id " +
                                       ctx.request_id + ")");
  } catch (...) {
    return Status(Code::kInternal, "internal error (request id " +
                                       ctx.request_id + ")");
  }
}

Status BalanceService::Call(const MethodSpec& method, pb::Message* request,
                            pb::Message* response, const CallContext& ctx,
                            CallOutcome* outcome) {
  CallOutcome local;
  if (outcome == nullptr) outcome = &local;
  if (method.kind != MethodSpec::Kind::kUnary) {
    return Status(Code::kUnimplemented, method.name + " is a stream, not a unary call");
  }
  bool bypass = false;
  if (balance::v1::RequestOptions* options = MutableOptions(request)) {
    bypass = options->bypass_cache();
    // Options never change a result: exclude them from the key.
    pb::Message* m = request;
    m->GetReflection()->ClearField(
        m, m->GetDescriptor()->FindFieldByName("options"));
  }
  CanonicalizeSignedZeros(request);
  Status valid = method.normalize(request, limits_);
  if (!valid.ok()) return valid;
  if (ctx.IsCancelled()) {
    return Status(Code::kCancelled, "call cancelled or deadline exceeded");
  }

  const bool use_cache = method.cacheable && cache_enabled_ && !bypass;
  std::string key;
  if (use_cache) {
    key = CacheKey(method, *request);
    if (std::optional<std::string> hit = cache_->Get(key)) {
      if (DecodeCachedResponse(method.name, *hit, response)) {
        counters_.hits++;
        outcome->cache = balance::v1::CACHE_STATUS_HIT;
        if (ResponseMetadata* md = MutableResponseMetadata(response)) {
          md->set_cache(outcome->cache);
          md->set_cache_key(key);
        }
        return Status::Ok();
      }
      response->Clear();  // unreadable entry: recompute and overwrite it
    }
    counters_.misses++;
  } else if (method.cacheable && bypass) {
    counters_.bypassed++;
  }

  Status s = Compute(method, *request, response, ctx);
  if (!s.ok()) {
    response->Clear();
    return s;
  }
  ResponseMetadata* md = MutableResponseMetadata(response);
  if (md != nullptr) {
    md->set_algorithm_version(kAlgorithmVersion);
    md->set_server_version(kServerVersion);
    md->clear_cache();
  }
  if (!method.cacheable) return Status::Ok();
  if (use_cache) {
    if (cache_->Put(key, EncodeCachedResponse(method.name, *response))) {
      outcome->cache = balance::v1::CACHE_STATUS_MISS;
      if (md != nullptr) md->set_cache_key(key);
    } else {
      counters_.write_failures++;
      outcome->cache = balance::v1::CACHE_STATUS_UNAVAILABLE;
      if (md != nullptr) {
        md->add_warnings("result cache unavailable (" + cache_->Stats().status +
                         "); result not cached");
      }
    }
  } else {
    outcome->cache = bypass ? balance::v1::CACHE_STATUS_BYPASS
                            : balance::v1::CACHE_STATUS_UNAVAILABLE;
  }
  if (md != nullptr) md->set_cache(outcome->cache);
  return Status::Ok();
}

void BalanceService::ScoreCohortItem(balance::v1::CohortRequest* request,
                                     balance::v1::CohortResult* result,
                                     const CallContext& ctx) {
  result->set_correlation_id(request->correlation_id());
  // The item is answered by the method whose request type the set oneof
  // field has; the response goes to the CohortResult field of the same name
  // (tests/e2e checks that every oneof field has its method and result).
  const pb::OneofDescriptor* oneof =
      balance::v1::CohortRequest::descriptor()->FindOneofByName("request");
  const pb::FieldDescriptor* field =
      request->GetReflection()->GetOneofFieldDescriptor(*request, oneof);
  const MethodSpec* method =
      field == nullptr ? nullptr : FindMethodByRequestType(field->message_type());
  const pb::FieldDescriptor* result_field =
      field == nullptr
          ? nullptr
          : balance::v1::CohortResult::descriptor()->FindFieldByName(field->name());
  Status s;
  if (method == nullptr || result_field == nullptr) {
    std::string names;
    for (int k = 0; k < oneof->field_count(); ++k) {
      names += (k ? ", " : "") + oneof->field(k)->name();
    }
    s = Status::InvalidField("request", "exactly one of " + names + " must be set");
  } else {
    s = Call(*method, request->GetReflection()->MutableMessage(request, field),
             result->GetReflection()->MutableMessage(result, result_field), ctx,
             nullptr);
  }
  if (!s.ok()) *result->mutable_error() = s.ToProto();
}

const MethodSpec* BalanceService::FindMethodByRequestType(
    const pb::Descriptor* request_type) const {
  for (const MethodSpec& m : methods_) {
    if (m.request_prototype->GetDescriptor() == request_type) return &m;
  }
  return nullptr;
}

balance::v1::Capabilities BalanceService::Capabilities() const {
  balance::v1::Capabilities caps;
  caps.set_server_version(kServerVersion);
  caps.set_algorithm_version(kAlgorithmVersion);
  for (const MethodSpec& m : methods_) {
    auto* info = caps.add_methods();
    info->set_name(m.name);
    info->set_rest_route(m.rest_verb + " " + m.rest_path);
    info->set_available(true);
    info->set_core_module(m.core_module);
    if (m.describe) m.describe(&caps);
  }
  auto* l = caps.mutable_limits();
  l->set_max_request_bytes(limits_.max_request_bytes);
  l->set_max_trials(limits_.max_trials);
  l->set_max_channels(limits_.max_channels);
  l->set_max_total_values(limits_.max_total_values);
  l->set_max_concurrent_requests(limits_.max_concurrent);
  const balance::storage::CacheStats stats = cache_->Stats();
  caps.set_cache_enabled(cache_enabled_ && !stats.degraded);
  caps.set_cache_status(cache_enabled_ ? stats.status : "disabled");
  return caps;
}

}  // namespace balance::server
