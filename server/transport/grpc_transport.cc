#include "server/transport/grpc_transport.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <deque>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/support/proto_buffer_reader.h>

#include "balance/v1/balance.grpc.pb.h"

namespace balance::server {
namespace {

using Clock = std::chrono::steady_clock;
namespace pb = google::protobuf;

std::string Metadata(const grpc::ServerContext* ctx, const char* key) {
  const auto& md = ctx->client_metadata();
  auto it = md.find(key);
  if (it == md.end()) return "";
  return std::string(it->second.data(), it->second.size());
}

grpc::Status ToGrpc(const Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), s.message(),
                      s.ToProto().SerializeAsString());
}

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

}  // namespace

// balance.v1.BalanceService served from the method table: one handler per
// rpc of the proto service, each parsing the raw request into the entry's
// message type, so no method is written twice and a method in the proto
// without a table entry (or with other message types) stops the server
// from starting. Registered under the proto service's name, so reflection
// and health see the usual service.
class GrpcTransport::Impl final : public grpc::Service {
 public:
  explicit Impl(TransportContext* ctx) : ctx_(ctx) {}

  /// Adds one handler per rpc; false with a message when the table and
  /// the proto service disagree.
  bool RegisterTable(std::string* error) {
    const pb::ServiceDescriptor* service = ProtoService();
    for (int i = 0; i < service->method_count(); ++i) {
      const pb::MethodDescriptor* rpc = service->method(i);
      const MethodSpec* m = ctx_->service->FindMethod(rpc->name());
      if (m == nullptr || m->request_prototype->GetDescriptor() != rpc->input_type() ||
          m->response_prototype->GetDescriptor() != rpc->output_type()) {
        *error = "method table has no entry matching rpc " + rpc->full_name();
        return false;
      }
      const bool stream = m->kind == MethodSpec::Kind::kItemStream;
      if (stream != (rpc->client_streaming() && rpc->server_streaming())) {
        *error = "method table kind of " + rpc->name() + " differs from the proto";
        return false;
      }
      paths_.push_back("/" + service->full_name() + "/" + rpc->name());
      if (stream) {
        AddMethod(new grpc::internal::RpcServiceMethod(
            paths_.back().c_str(), grpc::internal::RpcMethod::BIDI_STREAMING,
            new grpc::internal::BidiStreamingHandler<Impl, grpc::ByteBuffer, grpc::ByteBuffer>(
                [m](Impl* self, grpc::ServerContext* c,
                    grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>* s) {
                  return self->Stream(*m, c, s);
                },
                this)));
      } else {
        AddMethod(new grpc::internal::RpcServiceMethod(
            paths_.back().c_str(), grpc::internal::RpcMethod::NORMAL_RPC,
            new grpc::internal::RpcMethodHandler<Impl, grpc::ByteBuffer, grpc::ByteBuffer>(
                [m](Impl* self, grpc::ServerContext* c, const grpc::ByteBuffer* in,
                    grpc::ByteBuffer* out) { return self->Unary(*m, c, in, out); },
                this)));
      }
    }
    if (static_cast<size_t>(service->method_count()) != ctx_->service->methods().size()) {
      *error = "method table has entries that are not rpcs of " + service->full_name();
      return false;
    }
    return true;
  }

 private:
  static const pb::ServiceDescriptor* ProtoService() {
    return balance::v1::Capabilities::descriptor()->file()->FindServiceByName(
        "BalanceService");
  }

  bool Authorized(const grpc::ServerContext* c) const {
    return ctx_->auth.Check(Metadata(c, "authorization"));
  }

  void Finish(const std::string& method, const Status& s, Clock::time_point start,
              size_t in, size_t out, const std::string& cache,
              const std::string& rid) {
    const double seconds =
        std::chrono::duration<double>(Clock::now() - start).count();
    ctx_->metrics->EndRequest();
    ctx_->metrics->Record("grpc", method, ToString(s.code()), seconds, in, out);
    ctx_->access_log->Write("grpc", method, static_cast<int>(s.code()),
                            ToString(s.code()), seconds, in, out, cache, rid);
  }

  grpc::Status Unary(const MethodSpec& m, grpc::ServerContext* c,
                     const grpc::ByteBuffer* in, grpc::ByteBuffer* out) {
    const auto start = Clock::now();
    ctx_->metrics->BeginRequest();
    const std::string rid = MakeRequestId(Metadata(c, "x-request-id"));
    c->AddInitialMetadata("x-request-id", rid);
    const size_t in_bytes = in->Length();
    Status s;
    CallOutcome outcome;
    size_t out_bytes = 0;
    if (!Authorized(c)) {
      s = Status(Code::kUnauthenticated, "missing or invalid bearer token");
    } else {
      std::unique_ptr<pb::Message> request(m.request_prototype->New());
      std::unique_ptr<pb::Message> response(m.response_prototype->New());
      if (!Parse(*in, request.get())) {
        s = NotParsed(*request);
      } else {
        CallContext call{[c] { return c->IsCancelled(); }, rid};
        s = ctx_->service->Call(m, request.get(), response.get(), call, &outcome);
      }
      if (s.ok()) {
        bool own = false;
        grpc::SerializationTraits<pb::Message>::Serialize(*response, out, &own);
        out_bytes = out->Length();
      }
    }
    const char* cache = CacheHeader(outcome.cache);
    if (*cache) c->AddInitialMetadata("x-cache", cache);
    Finish(m.name, s, start, in_bytes, out_bytes, cache, rid);
    return ToGrpc(s);
  }

  grpc::Status Stream(const MethodSpec& m, grpc::ServerContext* c,
                      grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>* stream) {
    const auto start = Clock::now();
    ctx_->metrics->BeginRequest();
    const std::string rid = MakeRequestId(Metadata(c, "x-request-id"));
    c->AddInitialMetadata("x-request-id", rid);
    Status s;
    size_t in = 0, out = 0;
    if (!Authorized(c)) {
      s = Status(Code::kUnauthenticated, "missing or invalid bearer token");
    } else {
      CallContext call{[c] { return c->IsCancelled(); }, rid};
      grpc::ByteBuffer item_bytes;
      std::unique_ptr<pb::Message> item(m.request_prototype->New());
      std::unique_ptr<pb::Message> result(m.response_prototype->New());
      while (stream->Read(&item_bytes)) {
        if (c->IsCancelled()) {
          s = Status(Code::kCancelled, "call cancelled or deadline exceeded");
          break;
        }
        in += item_bytes.Length();
        item->Clear();
        result->Clear();
        if (!Parse(item_bytes, item.get())) {
          s = NotParsed(*item);  // the stream is out of step: end it
          break;
        }
        m.answer_item(item.get(), result.get(), call);
        grpc::ByteBuffer result_bytes;
        bool own = false;
        grpc::SerializationTraits<pb::Message>::Serialize(*result, &result_bytes, &own);
        out += result_bytes.Length();
        if (!stream->Write(result_bytes)) break;
      }
    }
    Finish(m.name, s, start, in, out, "", rid);
    return ToGrpc(s);
  }

  static bool Parse(const grpc::ByteBuffer& bytes, pb::Message* message) {
    grpc::ByteBuffer copy(bytes);  // shares the slices; the reader consumes
    grpc::ProtoBufferReader reader(&copy);
    return message->ParseFromZeroCopyStream(&reader);
  }

  static Status NotParsed(const pb::Message& message) {
    return Status(Code::kInvalidArgument,
                  "request is not a serialized " + message.GetDescriptor()->full_name(),
                  {FieldViolation{"request", "must be a valid binary protobuf"}});
  }

  TransportContext* ctx_;
  std::deque<std::string> paths_;  // RpcServiceMethod keeps the char pointer
};

GrpcTransport::GrpcTransport(TransportContext* ctx)
    : ctx_(ctx), impl_(std::make_unique<Impl>(ctx)) {}

GrpcTransport::~GrpcTransport() {
  if (server_) {
    server_->Shutdown(std::chrono::system_clock::now());
    server_->Wait();
  }
}

bool GrpcTransport::Start(const GrpcOptions& options, std::string* error) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!options.tls_cert_file.empty() || !options.tls_key_file.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
    if (!ReadFile(options.tls_key_file, &pair.private_key) ||
        !ReadFile(options.tls_cert_file, &pair.cert_chain)) {
      *error = "--tls-cert/--tls-key: cannot read the certificate or key file";
      return false;
    }
    ssl.pem_key_cert_pairs.push_back(std::move(pair));
    creds = grpc::SslServerCredentials(ssl);
  } else {
    creds = grpc::InsecureServerCredentials();
  }
  if (!impl_->RegisterTable(error)) return false;
  builder.AddListeningPort(options.address, creds, &port_);
  builder.RegisterService(impl_.get());
  const auto& limits = ctx_->service->limits();
  builder.SetMaxReceiveMessageSize(static_cast<int>(
      std::min<uint64_t>(limits.max_request_bytes, INT32_MAX)));
  builder.SetMaxSendMessageSize(INT32_MAX);
  grpc::ResourceQuota quota("balance-id");
  const int threads = options.max_threads > 0
                          ? options.max_threads
                          : std::max(16u, 4 * std::thread::hardware_concurrency());
  quota.SetMaxThreads(threads);
  builder.SetResourceQuota(quota);
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    *error = "cannot listen on gRPC address " + options.address;
    server_.reset();
    return false;
  }
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus("", true);
  health->SetServingStatus(balance::v1::BalanceService::service_full_name(), true);
  return true;
}

void GrpcTransport::SetNotServing() {
  if (!server_) return;
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus("", false);
  health->SetServingStatus(balance::v1::BalanceService::service_full_name(), false);
}

void GrpcTransport::Shutdown(std::chrono::system_clock::time_point deadline) {
  if (server_) server_->Shutdown(deadline);
}

void GrpcTransport::Wait() {
  if (server_) server_->Wait();
}

}  // namespace balance::server
