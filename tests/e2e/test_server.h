// In-process server on loopback port 0 (both transports, a real SQLite file
// in a temp dir) plus small gRPC/REST client helpers for the e2e suites.
#pragma once

// Eigen before httplib.h: httplib pulls in <resolv.h>, whose `_res` macro
// breaks Eigen's product kernels (they name a parameter _res).
#include <Eigen/Dense>
#include <httplib.h>

#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "balance/v1/balance.grpc.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "server/app/server_app.h"

namespace balance::e2e {

/// A fresh temp directory removed on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Default test config: port 0 everywhere, no access log, cache in `dir`.
server::ServerConfig TestConfig(const std::filesystem::path& dir);

class TestServer {
 public:
  explicit TestServer(server::ServerConfig config);
  ~TestServer();
  server::ServerApp& app() { return *app_; }
  int rest_port() const { return app_->rest_port(); }
  int grpc_port() const { return app_->grpc_port(); }

  std::unique_ptr<balance::v1::BalanceService::Stub> Stub() const;
  std::shared_ptr<grpc::Channel> Channel() const;
  std::unique_ptr<httplib::Client> Rest() const;

 private:
  std::unique_ptr<server::ServerApp> app_;
};

/// n_T trials of x[t+1] = A x[t] + w[t] (w ~ N(0, I)), fixed seed, as a
/// Recording with channel_count = A.rows().
balance::v1::Recording SimulateAr1(const Eigen::MatrixXd& A, int trials,
                                   int samples, uint32_t seed);

/// The google.rpc.BadRequest field violations carried by a gRPC status.
std::vector<std::pair<std::string, std::string>> GrpcFieldViolations(
    const grpc::Status& status);

/// The "fieldViolations" of a REST error body (empty if none / not JSON).
std::vector<std::pair<std::string, std::string>> RestFieldViolations(
    const std::string& body);
/// error.status of a REST error body.
std::string RestErrorStatus(const std::string& body);

/// Closes the writing side of a ScoreCohort stream, appends every result to
/// `results` and returns the call's final status.
inline grpc::Status FinishCohort(
    grpc::ClientReaderWriter<balance::v1::CohortRequest, balance::v1::CohortResult>* stream,
    std::vector<balance::v1::CohortResult>* results) {
  stream->WritesDone();
  balance::v1::CohortResult r;
  while (stream->Read(&r)) results->push_back(r);
  return stream->Finish();
}

}  // namespace balance::e2e
