#include "server/transport/grpc_transport.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>

#include "balance/v1/balance.grpc.pb.h"

namespace balance::server {
namespace {

using Clock = std::chrono::steady_clock;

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

class GrpcTransport::Impl final : public balance::v1::BalanceService::Service {
 public:
  explicit Impl(TransportContext* ctx) : ctx_(ctx) {}

  grpc::Status GetCapabilities(grpc::ServerContext* c,
                               const balance::v1::GetCapabilitiesRequest* req,
                               balance::v1::Capabilities* resp) override {
    return Unary("GetCapabilities", c, req, resp);
  }
  grpc::Status IdentifySystem(grpc::ServerContext* c,
                              const balance::v1::IdentifySystemRequest* req,
                              balance::v1::IdentifySystemResponse* resp) override {
    return Unary("IdentifySystem", c, req, resp);
  }
  grpc::Status DesignLqr(grpc::ServerContext* c,
                         const balance::v1::DesignLqrRequest* req,
                         balance::v1::DesignLqrResponse* resp) override {
    return Unary("DesignLqr", c, req, resp);
  }
  grpc::Status SimulateTrials(grpc::ServerContext* c,
                              const balance::v1::SimulateTrialsRequest* req,
                              balance::v1::SimulateTrialsResponse* resp) override {
    return Unary("SimulateTrials", c, req, resp);
  }
  grpc::Status FitDelayedPd(grpc::ServerContext* c,
                            const balance::v1::FitDelayedPdRequest* req,
                            balance::v1::FitDelayedPdResponse* resp) override {
    return Unary("FitDelayedPd", c, req, resp);
  }
  grpc::Status AnalyzeDelayStability(
      grpc::ServerContext* c,
      const balance::v1::AnalyzeDelayStabilityRequest* req,
      balance::v1::AnalyzeDelayStabilityResponse* resp) override {
    return Unary("AnalyzeDelayStability", c, req, resp);
  }
  grpc::Status AnalyzeStrategies(
      grpc::ServerContext* c, const balance::v1::AnalyzeStrategiesRequest* req,
      balance::v1::AnalyzeStrategiesResponse* resp) override {
    return Unary("AnalyzeStrategies", c, req, resp);
  }
  grpc::Status FitStrategyObjectives(
      grpc::ServerContext* c, const balance::v1::FitStrategyObjectivesRequest* req,
      balance::v1::FitStrategyObjectivesResponse* resp) override {
    return Unary("FitStrategyObjectives", c, req, resp);
  }

  grpc::Status LookupResult(grpc::ServerContext* c,
                            const balance::v1::LookupResultRequest* req,
                            balance::v1::CohortResult* resp) override {
    return Unary("LookupResult", c, req, resp);
  }

  grpc::Status ScoreCohort(
      grpc::ServerContext* c,
      grpc::ServerReaderWriter<balance::v1::CohortResult,
                               balance::v1::CohortRequest>* stream) override {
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
      balance::v1::CohortRequest request;
      while (stream->Read(&request)) {
        if (c->IsCancelled()) {
          s = Status(Code::kCancelled, "call cancelled or deadline exceeded");
          break;
        }
        in += request.ByteSizeLong();
        balance::v1::CohortResult result;
        ctx_->service->ScoreCohortItem(&request, &result, call);
        out += result.ByteSizeLong();
        if (!stream->Write(result)) break;
        request.Clear();
      }
    }
    Finish("ScoreCohort", s, start, in, out, "", rid);
    return ToGrpc(s);
  }

 private:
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

  template <class Req, class Resp>
  grpc::Status Unary(const char* name, grpc::ServerContext* c, const Req* req,
                     Resp* resp) {
    const auto start = Clock::now();
    ctx_->metrics->BeginRequest();
    const std::string rid = MakeRequestId(Metadata(c, "x-request-id"));
    c->AddInitialMetadata("x-request-id", rid);
    const size_t in = req->ByteSizeLong();
    Status s;
    CallOutcome outcome;
    if (!Authorized(c)) {
      s = Status(Code::kUnauthenticated, "missing or invalid bearer token");
    } else if (const MethodSpec* m = ctx_->service->FindMethod(name)) {
      CallContext call{[c] { return c->IsCancelled(); }, rid};
      // The request object belongs to this call (it is not a const object),
      // so normalizing it in place avoids copying megabytes of samples.
      s = ctx_->service->Call(*m, const_cast<Req*>(req), resp, call, &outcome);
    } else {
      s = Status(Code::kUnimplemented, std::string(name) + " is not served");
    }
    const char* cache = CacheHeader(outcome.cache);
    if (*cache) c->AddInitialMetadata("x-cache", cache);
    const size_t out = s.ok() ? resp->ByteSizeLong() : 0;
    Finish(name, s, start, in, out, cache, rid);
    return ToGrpc(s);
  }

  TransportContext* ctx_;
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
